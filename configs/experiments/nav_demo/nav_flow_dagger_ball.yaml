# nav_flow_dagger_ball: round 3 of models/nav_demo's DAgger chain (README.md here), aimed at the
# ball, the target every failure of round 2 is (docs/experiments/nav.md, "Closed-loop
# diagnosis"): the round-2 policy (nav_flow_dagger2.yaml) drives alone in ball episodes only, and
# is fine-tuned (init) on the expert episodes, both earlier DAgger sets and these, a quarter each.
# Data: the three sets of nav_flow_dagger2.yaml, then
#   vla record --task nav --interface twist --dagger-policy runs/nav_flow_dagger2/checkpoints/step_001500 \
#     --dagger-beta 0 --dagger-max-steps 400 --episodes 150 --seed 5 --width 128 --height 128 \
#     --targets ball --out data/nav_dagger_ball
# Train:  vla train --config configs/experiments/nav_demo/nav_flow_dagger_ball.yaml
base: nav_flow_dagger.yaml  # nav_flow.yaml with the DAgger fine-tuning settings
threads: 1  # as this round ran (nav_flow_dagger.yaml, round 1, ran on 2)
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
