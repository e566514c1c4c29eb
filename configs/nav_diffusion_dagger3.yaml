# nav_diffusion_dagger3: configs/nav_diffusion_dagger.yaml a third time, from
# nav_diffusion_dagger2's result (init): the same data and settings, 1500 more steps;
# 76 -> 80 of 102 closed-loop episodes (docs/training.md, "Results so far").
# Train:  vla train --config configs/nav_diffusion_dagger3.yaml  (after nav_diffusion_dagger2.yaml)
base: nav_diffusion_dagger.yaml
out: runs/nav_diffusion_dagger3
init: runs/nav_diffusion_dagger2/checkpoints/step_001500
