# nav_flow_dagger: one DAgger round on top of configs/nav_flow.yaml (docs/training.md, "nav_flow
# recipe"): the nav_flow policy drives, the scripted expert labels every state it visits, and the
# policy is fine-tuned (init) on the expert episodes plus those DAgger episodes, half and half.
# Data: nav_flow's data/nav_dart128, then the DAgger episodes of the nav_flow checkpoint:
#   vla record --task nav --interface twist --dagger-policy runs/nav_flow/checkpoints/step_002500 \
#     --dagger-beta 0.2 --dagger-max-steps 300 --episodes 300 --seed 1 --width 128 --height 128 \
#     --out data/nav_dagger1
# Train:  vla train --config configs/nav_flow_dagger.yaml  (init = that nav_flow checkpoint)
base: nav_flow.yaml  # everything not set below is configs/nav_flow.yaml's
# Fine-tuning settings every DAgger round shares (the later rounds take them from this file):
optim: {lr: 3.0e-4}
schedule: {warmup_steps: 50}
steps: 1500
threads: 1
out: runs/nav_flow_dagger
init: runs/nav_flow/checkpoints/step_002500
stages:
  - name: train
    steps: 1500
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 1}
      - {kind: episodes, path: data/nav_dagger1, weight: 1}
