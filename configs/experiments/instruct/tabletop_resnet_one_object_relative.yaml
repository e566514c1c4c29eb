# The relative one-object probe with the ResNet image encoder (nn/resnet.h: 32-64-128 channels,
# 8 × 8 output grid at 128²) instead of the ViT's 16-pixel patches: the objects are 4-7 pixels.
base: tabletop_flow_one_object_relative.yaml
policy:
  vision_encoder: resnet
  resnet: {image_size: 128}
steps: 6000
out: runs/tabletop_resnet_one_object_relative
