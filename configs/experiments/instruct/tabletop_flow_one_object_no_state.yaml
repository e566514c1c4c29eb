# The one-object probe without the joint state: the policy sees only the overhead image (the arm
# is in it) and the instruction. The question is whether the state, from which smooth expert
# trajectories are easy to continue, keeps the policy from learning to look (the privileged-state
# probe succeeded once the object's position was in that state). No image shift, as in the
# shift-free run it is compared with.
base: tabletop_flow_one_object.yaml
policy:
  state_dim: 0
data:
  augment: {shift_px: 0}
out: runs/tabletop_flow_one_object_no_state
