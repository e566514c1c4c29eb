# nav_flow_dagger2: round 2 of models/nav_demo's DAgger chain (README.md here). The round-1
# policy (nav_flow_dagger.yaml) drives alone (beta 0: the expert only labels), and it is
# fine-tuned (init) on the expert episodes, the round-1 and the round-2 DAgger episodes, a third
# each.
# Data: nav_flow's data/nav_dart128, round 1's data/nav_dagger1, then
#   vla record --task nav --interface twist --dagger-policy runs/nav_flow_dagger/checkpoints/step_001500 \
#     --dagger-beta 0 --dagger-max-steps 400 --episodes 300 --seed 3 --width 128 --height 128 \
#     --out data/nav_dagger2
# Train:  vla train --config configs/experiments/nav_demo/nav_flow_dagger2.yaml
base: nav_flow_dagger.yaml  # nav_flow.yaml with the DAgger fine-tuning settings
threads: 1  # as this round ran (nav_flow_dagger.yaml, round 1, ran on 2)
out: runs/nav_flow_dagger2
init: runs/nav_flow_dagger/checkpoints/step_001500
stages:
  - name: train
    steps: 1500
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 1}
      - {kind: episodes, path: data/nav_dagger1, weight: 1}
      - {kind: episodes, path: data/nav_dagger2, weight: 1}
