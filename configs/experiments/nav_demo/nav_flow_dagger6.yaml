# nav_flow_dagger6: round 6 of models/nav_demo's DAgger chain (README.md here). The round-5
# policy (nav_flow_dagger5.yaml) drives alone, half of the episodes on the ball, and is
# fine-tuned (init) on the expert episodes and both of its DAgger sets, a third each.
# Data: the two sets of nav_flow_dagger5.yaml, then
#   vla record --task nav --interface twist --dagger-policy runs/nav_flow_dagger5/checkpoints/step_001500 \
#     --dagger-beta 0 --dagger-max-steps 400 --episodes 300 --seed 8 --width 128 --height 128 \
#     --targets ball,ball,medkit,trash_bin --out data/nav_dagger6
# Train:  vla train --config configs/experiments/nav_demo/nav_flow_dagger6.yaml
base: nav_flow_dagger.yaml  # nav_flow.yaml with the DAgger fine-tuning settings
threads: 1  # as this round ran (nav_flow_dagger.yaml, round 1, ran on 2)
out: runs/nav_flow_dagger6
init: runs/nav_flow_dagger5/checkpoints/step_001500
stages:
  - name: train
    steps: 1500
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 1}
      - {kind: episodes, path: data/nav_dagger5, weight: 1}
      - {kind: episodes, path: data/nav_dagger6, weight: 1}
