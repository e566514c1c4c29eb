# loco_lmo: the loco world's low-level locomotion controller (seed 004's LMO), trained by PPO on
# the robot alone at 50 Hz, with the discrete command interface (forward/backward, lateral and
# yaw flags, a stance height) and the seed's two-phase curriculum: phase 1 basic gait under
# random upper-body poses, phase 2 cruising speeds, terminal yaw drift, replayed arm motions,
# no leg motion when standing (docs/loco.md). After training, the test protocol runs with the
# arms at rest and with arm motion: OUT/protocol.json (stopping error, yaw drift, falls/hour).
#   vla train --task loco --recipe lmo              (Ctrl-C checkpoints; --resume continues)
out: runs/loco_lmo
rl:
  world: loco
  task: lmo
  num_envs: 256
  env_threads: 2
  eval_episodes: 8
ppo:
  total_steps: 8000000
  steps_per_env: 24
  actor_hidden: [256, 128]
  critic_hidden: [256, 128]
  curriculum:
    - {phase: 1, start_step: 0}
    - {phase: 2, start_step: 5000000}
