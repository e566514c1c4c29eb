# loco_velocity: the baseline for loco_lmo — the same robot, network, PPO settings, budget and
# arm disturbances (random poses, then replayed motions), but continuous velocity commands and
# none of phase 2's precision terms (cruise speeds, yaw drift, standing still). Its test
# protocol gets the flags as cruise velocities. Compare OUT/protocol.json with loco_lmo's.
#   vla train --task loco --recipe velocity
base: loco_lmo.yaml
out: runs/loco_velocity
rl:
  task: velocity
