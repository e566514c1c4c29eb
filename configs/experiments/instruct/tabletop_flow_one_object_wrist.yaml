# The one-object probe with the overhead view and a wrist camera (on the gripper, looking along
# the tool): the object fills many pixels in the last centimetres, where the overhead view gives
# it 4-7. No image shift, as in the shift-free overhead-only run it is compared with.
# Data: vla record --task tabletop --family pick_place --setting graspables=1 --camera wrist
#         --episodes 200 --out data/tabletop_pick_one_wrist
base: tabletop_flow_one_object.yaml
policy:
  cameras: [overhead, wrist]
data:
  path: data/tabletop_pick_one_wrist
  augment: {shift_px: 0}
out: runs/tabletop_flow_one_object_wrist
