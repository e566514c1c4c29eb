# Do more pixels let the encoder find the object? At 128×128 the object is 4-7 pixels wide, under
# half a 16-pixel patch, and the reset-frame readout misses it by 8/18-24 cm (x/y; session 10,
# docs/experiments/instruct.md). Here a fresh vision side and readout learn from reset frames
# alone (the arm at home: no arm to read the object's place from), 3,000 steps, at 224×224 from
# frames rendered at 224; tabletop_localise_res128.yaml is the same at 128. Measured on the
# suite's reset frames (vla eval --max-steps 1 --env-setting privileged_state=1). The action side
# is untrained: only the readout figures mean anything.
# Data: vla record --task tabletop --family pick_place --setting graspables=1
#         --setting privileged_state=1 --setting max_episode_s=1.05 --episodes 1000 --stills 1
#         --stills-at-reset --seed 8 --width 224 --height 224 --out data/tabletop_pick_one_reset224_8
base: tabletop_flow_one_object_aux.yaml
policy:
  image_size: 224
stages:
  - name: localise
    steps: 3000
    trainable: [vision, projector, camera_embed, aux_queries, aux_head]
    data:
      - {kind: stills, path: data/tabletop_pick_one_reset224_8, weight: 1}
eval_every: 500
checkpoint_every: 1000
out: runs/tabletop_localise_res224
