# The grounding probe: tabletop_flow_overhead.yaml on sparse scenes, one graspable object (plus
# the bin and the bowl), where no language is needed to know what to pick.
# Data: vla record --task tabletop --family pick_place --setting graspables=1 --episodes 200
#         --out data/tabletop_pick_one
base: tabletop_flow_overhead.yaml
data:
  path: data/tabletop_pick_one
steps: 10000
eval_every: 1000
checkpoint_every: 2500
out: runs/tabletop_flow_one_object
