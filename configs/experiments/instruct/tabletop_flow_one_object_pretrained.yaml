# tabletop_flow_one_object_stills.yaml after a vision pretraining stage (the seed's pretrained
# encoder, DINOv2's role, made here from the world's frames): 3,000 steps on the still-frame set
# alone train the vision encoder, its projector and the localisation readout to find the object;
# then the whole policy trains on the episodes with the stills still in the mix.
base: tabletop_flow_one_object_stills.yaml
stages:
  - name: localise
    steps: 3000
    trainable: [vision, projector, camera_embed, aux_queries, aux_head]
    data:
      - {kind: stills, path: data/tabletop_pick_one_stills, weight: 1}
  - name: train
    steps: 10000
    data:
      - {kind: episodes, path: data/tabletop_pick_one_privileged, weight: 1}
      - {kind: stills, path: data/tabletop_pick_one_stills, weight: 1}
out: runs/tabletop_flow_one_object_pretrained
