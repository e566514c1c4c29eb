# tabletop_localise_res224.yaml at the world's 128×128: the same 1,000 scenes (seed 8), a fresh
# vision side and readout, 3,000 steps on the reset frames alone.
base: tabletop_flow_one_object_aux.yaml
stages:
  - name: localise
    steps: 3000
    trainable: [vision, projector, camera_embed, aux_queries, aux_head]
    data:
      - {kind: stills, path: data/tabletop_pick_one_reset_8, weight: 1}
eval_every: 500
checkpoint_every: 1000
out: runs/tabletop_localise_res128
