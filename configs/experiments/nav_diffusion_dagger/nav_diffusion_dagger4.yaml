# nav_diffusion_dagger4: configs/experiments/nav_diffusion_dagger/nav_diffusion_dagger.yaml a fourth time, from
# nav_diffusion_dagger3's result (init): the same data and settings, 1500 more steps;
# 80 -> 82 of 102 closed-loop episodes (docs/experiments/nav.md, "Results").
# Train:  vla train --config configs/experiments/nav_diffusion_dagger/nav_diffusion_dagger4.yaml
base: nav_diffusion_dagger.yaml
out: runs/nav_diffusion_dagger4
init: runs/nav_diffusion_dagger3/checkpoints/step_001500
