# nav_diffusion_dagger: configs/nav_diffusion.yaml's policy fine-tuned (init) on the expert
# episodes (half of the batches) and nav_flow's DAgger sets of rounds 5-7 (a sixth each): states
# that nav_flow policies visit, labelled by the scripted expert. With the expert set at a quarter
# instead (or from scratch on the mix) this head got worse; at a half it went from 52 to 66 of 102
# closed-loop episodes (docs/experiments/nav.md, "Results").
# Data: data/nav_dart128 and data/nav_dagger5-7 (their commands: configs/experiments/nav_demo/
# nav_flow_dagger5.yaml, nav_flow_dagger6.yaml, nav_flow_dagger7.yaml; scripts/reproduce nav_demo).
# Train:  vla train --config configs/nav_diffusion.yaml, then
#         vla train --config configs/experiments/nav_diffusion_dagger/nav_diffusion_dagger.yaml
# (scripts/reproduce nav_diffusion_dagger runs the chain)
base: ../../nav_diffusion.yaml
optim: {lr: 3.0e-4}
schedule: {warmup_steps: 50}
steps: 1500
out: runs/nav_diffusion_dagger
init: runs/nav_diffusion/checkpoints/step_002000
stages:
  - name: train
    steps: 1500
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 3}
      - {kind: episodes, path: data/nav_dagger5, weight: 1}
      - {kind: episodes, path: data/nav_dagger6, weight: 1}
      - {kind: episodes, path: data/nav_dagger7, weight: 1}
