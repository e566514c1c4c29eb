# The one-object probe with privileged auxiliary targets: the privileged-state data (object and
# target positions after the joint state), but the policy reads only the 7 joint values and the
# overhead image; it predicts the 8 privileged values from its camera tokens as an auxiliary
# loss (policy.aux_state_dims), meant to teach the vision encoder where the objects are. act()
# needs no privileged values: eval with --env-setting graspables=1 only.
base: tabletop_flow_one_object.yaml
policy:
  state_dim: 7
  aux_state_dims: 8  # TabletopEnv::kPrivilegedStateDim
  aux_weight: 1.0
data:
  path: data/tabletop_pick_one_privileged
  augment: {shift_px: 0}  # a shifted image would disagree with the positions it must predict
out: runs/tabletop_flow_one_object_aux
