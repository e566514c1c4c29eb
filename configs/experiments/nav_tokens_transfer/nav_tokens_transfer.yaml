# nav_tokens_transfer: the 256-bin token head on the trunk of a trained nav_flow policy (recipe key
# `transfer`): vision encoder, projector, camera embedding and language backbone start from
# models/nav_demo (nav_flow's seventh DAgger round), and the whole policy then trains on the
# expert episodes alone, as configs/nav_tokens.yaml. Why: configs/nav_tokens.yaml from scratch
# stalls near 80% (its failures: the target in view and the policy turning on, or driving on
# with nothing in view), and its DAgger sets made it worse (docs/experiments/nav.md); the flow trunk
# already finds the targets. 98 of 102 closed-loop episodes (docs/experiments/nav.md,
# "Results"). 2 m 57 s of training on one core.
# The tokenizer must be the flow policy's: the backbone's token embeddings are indexed by its ids.
# Data: data/nav_dart128 (configs/nav_flow.yaml).
# Train:  vla train --config configs/experiments/nav_tokens_transfer/nav_tokens_transfer.yaml   (transfer.from = models/nav_demo)
base: ../../nav_tokens.yaml
out: runs/nav_tokens_transfer
tokenizer: {path: models/nav_demo/tokenizer.json}
transfer: {from: models/nav_demo, modules: [vision, projector, camera_embed, backbone]}
