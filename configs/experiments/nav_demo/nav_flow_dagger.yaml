# nav_flow_dagger: round 1 of the DAgger chain that made models/nav_demo (README.md here;
# scripts/reproduce nav_demo runs it all). The nav_flow policy (configs/nav_flow.yaml) drives,
# with the expert's twist executed on 20 % of the steps; the scripted expert labels every state it
# visits, and the policy is fine-tuned (init) on the expert episodes plus those DAgger episodes,
# half and half.
# Data: nav_flow's data/nav_dart128, then the DAgger episodes of the nav_flow checkpoint:
#   vla record --task nav --interface twist --dagger-policy runs/nav_flow/checkpoints/step_001500 \
#     --dagger-beta 0.2 --dagger-max-steps 300 --episodes 300 --seed 1 --width 128 --height 128 \
#     --out data/nav_dagger1
# Train:  vla train --config configs/experiments/nav_demo/nav_flow_dagger.yaml
base: ../../nav_flow.yaml  # everything not set below is configs/nav_flow.yaml's
# Fine-tuning settings every DAgger round shares (the later rounds take them from this file);
# threads is round 1's own: it ran on 2, every later round states the 1 it ran on.
optim: {lr: 3.0e-4}
schedule: {warmup_steps: 50}
steps: 1500
threads: 2
out: runs/nav_flow_dagger
init: runs/nav_flow/checkpoints/step_001500
stages:
  - name: train
    steps: 1500
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 1}
      - {kind: episodes, path: data/nav_dagger1, weight: 1}
