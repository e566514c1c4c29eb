# tabletop_localise_res128.yaml with 8-pixel patches: the same 128×128 pixels in 256 tokens instead
# of 64, to tell whether the 224 run's difference comes from the pixels or from the token count.
base: tabletop_localise_res128.yaml
policy:
  vit: {patch_size: 8}
out: runs/tabletop_localise_patch8
