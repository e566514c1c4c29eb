# The privileged-state probe: tabletop_flow_one_object.yaml with the object's and the target's
# positions appended to the joint state (the tabletop setting privileged_state=1, 8 more values,
# TabletopEnv::privileged_state_values). A diagnostic, not a deployable policy: if it succeeds
# where the image-only policy fails, the failure is in seeing the object, not in acting on it.
# Data: vla record --task tabletop --family pick_place --setting graspables=1
#         --setting privileged_state=1 --episodes 200 --out data/tabletop_pick_one_privileged
# Eval: --env-setting graspables=1 --env-setting privileged_state=1
base: tabletop_flow_one_object.yaml
policy:
  state_dim: 15  # q1..q6, gripper opening, object (x, y, z, cos yaw, sin yaw), target (x, y, z)
data:
  path: data/tabletop_pick_one_privileged
  augment: {shift_px: 0}  # a shifted image would disagree with the state's positions
out: runs/tabletop_flow_one_object_privileged
