# tabletop_flow_one_object.yaml without the random image shift (±4 px): from a fixed overhead
# camera an object's image position is its table position, which a shift moves away from the
# actions' target. The baseline of the shift-free probes (keypoints, wrist, no state, aux).
base: tabletop_flow_one_object.yaml
data:
  augment: {shift_px: 0}
out: runs/tabletop_flow_one_object_no_shift
