# nav_diffusion_dagger5: the head's own DAgger round. The nav_diffusion_dagger4 policy drives
# alone (half of the episodes on the ball), the scripted expert labels every state it visits, and
# the policy is fine-tuned (init) on the expert episodes (half) and these (half): 82 -> 87 of 102
# closed-loop episodes (docs/experiments/nav.md, "Results").
# Data: the expert set, then two processes of 150 episodes each (seeds 14 and 15):
#   vla record --task nav --interface twist --dagger-policy runs/nav_diffusion_dagger4/checkpoints/step_001500 \
#     --dagger-beta 0 --dagger-max-steps 400 --episodes 150 --seed 14 --width 128 --height 128 \
#     --targets ball,ball,medkit,trash_bin --out data/nav_diff_dagger_s14
#   (the same with --seed 15 --out data/nav_diff_dagger_s15)
# Train:  vla train --config configs/experiments/nav_diffusion_dagger/nav_diffusion_dagger5.yaml
base: nav_diffusion_dagger.yaml
out: runs/nav_diffusion_dagger5
init: runs/nav_diffusion_dagger4/checkpoints/step_001500
stages:
  - name: train
    steps: 1500
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 2}
      - {kind: episodes, path: data/nav_diff_dagger_s14, weight: 1}
      - {kind: episodes, path: data/nav_diff_dagger_s15, weight: 1}
