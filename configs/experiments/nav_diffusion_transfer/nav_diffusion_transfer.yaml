# nav_diffusion_transfer: the diffusion head on the trunk of a trained nav_flow policy (recipe key
# `transfer`): vision encoder, projector, camera embedding and language backbone come from
# models/nav_demo (nav_flow's seventh DAgger round) and stay frozen; only the diffusion head
# trains, on the expert episodes and nav_flow's three DAgger sets (rounds 5-7), a quarter each.
# Why: every failure of the diffusion policies trained end to end was a timeout in which the
# target came into view and the policy kept turning (docs/experiments/nav.md): the trunk did not yet see
# the ball. The flow trunk does, after seven DAgger rounds. 93 of 102 closed-loop episodes
# (docs/experiments/nav.md, "Results"). 1 m 21 s of training on one core, after loading the sets.
# The tokenizer must be the flow policy's: the backbone's token embeddings are indexed by its ids.
# Data: data/nav_dart128 (configs/nav_flow.yaml) and data/nav_dagger5, 6, 7
#   (configs/experiments/nav_demo/nav_flow_dagger5.yaml, 6, 7: scripts/reproduce nav_demo).
# Train:  vla train --config configs/experiments/nav_diffusion_transfer/nav_diffusion_transfer.yaml   (transfer.from = models/nav_demo)
base: ../../nav_diffusion.yaml
out: runs/nav_diffusion_transfer
tokenizer: {path: models/nav_demo/tokenizer.json}
transfer: {from: models/nav_demo, modules: [vision, projector, camera_embed, backbone]}
stages:
  - name: train
    steps: 2000
    trainable: [head]
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 1}
      - {kind: episodes, path: data/nav_dagger5, weight: 1}
      - {kind: episodes, path: data/nav_dagger6, weight: 1}
      - {kind: episodes, path: data/nav_dagger7, weight: 1}
