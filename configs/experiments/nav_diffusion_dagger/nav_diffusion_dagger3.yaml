# nav_diffusion_dagger3: configs/experiments/nav_diffusion_dagger/nav_diffusion_dagger.yaml a third time, from
# nav_diffusion_dagger2's result (init): the same data and settings, 1500 more steps;
# 76 -> 80 of 102 closed-loop episodes (docs/experiments/nav.md, "Results").
# Train:  vla train --config configs/experiments/nav_diffusion_dagger/nav_diffusion_dagger3.yaml
base: nav_diffusion_dagger.yaml
out: runs/nav_diffusion_dagger3
init: runs/nav_diffusion_dagger2/checkpoints/step_001500
