# Can the encoder find the object without the arm's help? The readout of the pretrained run
# reads where the expert's arm heads (docs/experiments/instruct.md, session 10). Here only the
# vision side and the readout train on, 2,000 steps, with 2,000 reset frames (the arm at home,
# `vla record --stills 1 --stills-at-reset`) beside the random stills. Measured on reset frames
# by the suite (--max-steps 1) and by ReadoutProbe.DISABLED_ErrorByStep. The action head is not
# retrained, so only the readout figures mean anything.
# Data: vla record --task tabletop --family pick_place --setting graspables=1
#         --setting privileged_state=1 --setting max_episode_s=1.05 --episodes 1000 --stills 1
#         --stills-at-reset --seed 8 --out data/tabletop_pick_one_reset_8   (and --seed 9, _9)
base: tabletop_flow_one_object_pretrained.yaml
init: runs/tabletop_flow_one_object_pretrained/checkpoints/step_013000
stages:
  - name: localise
    steps: 2000
    trainable: [vision, projector, camera_embed, aux_queries, aux_head]
    data:
      - {kind: stills, path: data/tabletop_pick_one_reset_8, weight: 1}
      - {kind: stills, path: data/tabletop_pick_one_reset_9, weight: 1}
      - {kind: stills, path: data/tabletop_pick_one_stills, weight: 1}
eval_every: 500
checkpoint_every: 1000
out: runs/tabletop_localise_reset
