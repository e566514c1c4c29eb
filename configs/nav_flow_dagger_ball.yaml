# nav_flow_dagger_ball: a third DAgger round aimed at the ball, the target every failure of round 2
# is (docs/training.md, "Closed-loop diagnosis"): the round-2 policy (configs/nav_flow_dagger2.yaml)
# drives alone in ball episodes only, and is fine-tuned (init) on the expert episodes, both
# earlier DAgger sets and these, a quarter each.
# Data: the three sets of configs/nav_flow_dagger2.yaml, then
#   vla record --task nav --interface twist --dagger-policy runs/nav_flow_dagger2/checkpoints/step_001500 \
#     --dagger-beta 0 --dagger-max-steps 400 --episodes 150 --seed 5 --width 128 --height 128 \
#     --targets ball --out data/nav_dagger_ball
# Train:  vla train --config configs/nav_flow_dagger_ball.yaml  (init = the round-2 checkpoint)
base: nav_flow_dagger.yaml  # nav_flow.yaml with the DAgger fine-tuning settings
out: runs/nav_flow_dagger_ball
init: runs/nav_flow_dagger2/checkpoints/step_001500
stages:
  - name: train
    steps: 1500
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 1}
      - {kind: episodes, path: data/nav_dagger1, weight: 1}
      - {kind: episodes, path: data/nav_dagger2, weight: 1}
      - {kind: episodes, path: data/nav_dagger_ball, weight: 1}
