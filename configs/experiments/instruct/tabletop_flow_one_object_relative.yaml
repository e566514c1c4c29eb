# The one-object probe with the six joint targets predicted relative to the measured joints
# (policy.relative_action_dims), so the loss cannot fall by copying the state.
base: tabletop_flow_one_object.yaml
policy:
  relative_action_dims: [0, 1, 2, 3, 4, 5]
steps: 8000
checkpoint_every: 2000
out: runs/tabletop_flow_one_object_relative
