# The one-object probe with a keypoint image encoder: the ResNet (nn/resnet.h) cut to two stages
# (a 16 × 16 map at 128²) and read out by 32 spatial-softmax keypoints (`resnet.keypoints`),
# each token its attended feature and its expected image position, instead of the ViT's 8 × 8
# grid of 16-pixel patches: the objects are 4-7 pixels across. No image shift (it would move the
# coordinates away from the actions'), as in the shift-free ViT run it is compared with.
base: tabletop_flow_one_object.yaml
policy:
  vision_encoder: resnet
  resnet: {image_size: 128, widths: [32, 64], blocks_per_stage: 2, keypoints: 32}
data:
  augment: {shift_px: 0}
out: runs/tabletop_keypoints_one_object
