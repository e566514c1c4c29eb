# nav_flow_dagger5: a fifth DAgger round. The round-4 policy (configs/nav_flow_dagger_ball2.yaml,
# the models/nav_demo of 2026-12-15) drives alone, half of the episodes on the ball, and is
# fine-tuned (init) on the expert episodes (a third) and its own DAgger episodes (two thirds).
# Data: the expert set of configs/nav_flow.yaml, then
#   vla record --task nav --interface twist --dagger-policy runs/nav_flow_dagger_ball2/checkpoints/step_001500 \
#     --dagger-beta 0 --dagger-max-steps 400 --episodes 300 --seed 7 --width 128 --height 128 \
#     --targets ball,ball,medkit,trash_bin --out data/nav_dagger5
# Train:  vla train --config configs/nav_flow_dagger5.yaml  (init = the round-4 checkpoint)
base: nav_flow_dagger.yaml  # nav_flow.yaml with the DAgger fine-tuning settings
out: runs/nav_flow_dagger5
init: runs/nav_flow_dagger_ball2/checkpoints/step_001500
stages:
  - name: train
    steps: 1500
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 1}
      - {kind: episodes, path: data/nav_dagger5, weight: 2}
