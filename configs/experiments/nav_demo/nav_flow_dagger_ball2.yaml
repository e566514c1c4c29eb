# nav_flow_dagger_ball2: round 4 of models/nav_demo's DAgger chain (README.md here; the
# models/nav_demo of 2026-12-15). The round-3 policy (nav_flow_dagger_ball.yaml) drives alone,
# half of the episodes on the ball, and is fine-tuned (init) on the expert episodes and all four
# DAgger sets, a fifth each.
# Data: the four sets of nav_flow_dagger_ball.yaml, then
#   vla record --task nav --interface twist --dagger-policy runs/nav_flow_dagger_ball/checkpoints/step_001500 \
#     --dagger-beta 0 --dagger-max-steps 400 --episodes 200 --seed 6 --width 128 --height 128 \
#     --targets ball,ball,medkit,trash_bin --out data/nav_dagger_ball2
# Train:  vla train --config configs/experiments/nav_demo/nav_flow_dagger_ball2.yaml
base: nav_flow_dagger.yaml  # nav_flow.yaml with the DAgger fine-tuning settings
threads: 1  # as this round ran (nav_flow_dagger.yaml, round 1, ran on 2)
out: runs/nav_flow_dagger_ball2
init: runs/nav_flow_dagger_ball/checkpoints/step_001500
stages:
  - name: train
    steps: 1500
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 1}
      - {kind: episodes, path: data/nav_dagger1, weight: 1}
      - {kind: episodes, path: data/nav_dagger2, weight: 1}
      - {kind: episodes, path: data/nav_dagger_ball, weight: 1}
      - {kind: episodes, path: data/nav_dagger_ball2, weight: 1}
