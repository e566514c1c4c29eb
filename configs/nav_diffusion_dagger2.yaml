# nav_diffusion_dagger2: configs/nav_diffusion_dagger.yaml once more, from its result (init):
# the same data and settings, 1500 more steps; 66 -> 76 of 102 closed-loop episodes
# (docs/training.md, "Results so far").
# Train:  vla train --config configs/nav_diffusion_dagger2.yaml  (after nav_diffusion_dagger.yaml)
base: nav_diffusion_dagger.yaml
out: runs/nav_diffusion_dagger2
init: runs/nav_diffusion_dagger/checkpoints/step_001500
