# The control for tabletop_localise_reset.yaml: the same 2,000 steps on the random stills alone.
base: tabletop_localise_reset.yaml
stages:
  - name: localise
    steps: 2000
    trainable: [vision, projector, camera_embed, aux_queries, aux_head]
    data:
      - {kind: stills, path: data/tabletop_pick_one_stills, weight: 1}
out: runs/tabletop_localise_control
