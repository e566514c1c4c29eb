# The auxiliary-target probe (tabletop_flow_one_object_aux.yaml) co-trained on a still-frame set:
# 3,000 more one-object scenes, four random steps of each, on which only the localisation
# readout trains (data kind `stills`: image -> the privileged object and target positions). The
# camera tokens then learn where the object is from 3,200 scenes instead of 200, while the
# actions still come from the 200 expert episodes.
# Data: vla record --task tabletop --family pick_place --setting graspables=1
#         --setting privileged_state=1 --episodes 3000 --stills 4 --seed 7
#         --out data/tabletop_pick_one_stills
base: tabletop_flow_one_object_aux.yaml
stages:
  - name: train
    steps: 10000
    data:
      - {kind: episodes, path: data/tabletop_pick_one_privileged, weight: 1}
      - {kind: stills, path: data/tabletop_pick_one_stills, weight: 1}
out: runs/tabletop_flow_one_object_stills
