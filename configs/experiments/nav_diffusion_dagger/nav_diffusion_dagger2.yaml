# nav_diffusion_dagger2: configs/experiments/nav_diffusion_dagger/nav_diffusion_dagger.yaml once more, from its result (init):
# the same data and settings, 1500 more steps; 66 -> 76 of 102 closed-loop episodes
# (docs/experiments/nav.md, "Results").
# Train:  vla train --config configs/experiments/nav_diffusion_dagger/nav_diffusion_dagger2.yaml
base: nav_diffusion_dagger.yaml
out: runs/nav_diffusion_dagger2
init: runs/nav_diffusion_dagger/checkpoints/step_001500
