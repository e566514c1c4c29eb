// A small ResNet image encoder (basic residual blocks). GroupNorm instead of BatchNorm: policies
// train with small batches and run at batch 1, where batch statistics are useless (as in the
// Diffusion Policy ResNet). Output: the last feature map as tokens, one per spatial cell, or
// with `keypoints` K > 0 a spatial-softmax readout (Levine et al. 2016, robomimic): K learned
// attention maps over the cells, each giving a token of the feature it attends to and its
// expected image position (x, y in [-1, 1]) — sub-cell coordinates that grid tokens, which carry
// no position of their own, leave the policy to infer from their order.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace vla::nn {

struct ResNetConfig {
  std::int64_t image_size = 64;
  std::int64_t channels = 3;
  std::vector<std::int64_t> widths = {32, 64, 128};  // one stage each, stride 2 per stage
  std::int64_t blocks_per_stage = 1;
  std::int64_t groups = 8;     // GroupNorm groups (must divide every width)
  std::int64_t keypoints = 0;  // > 0: this many spatial-softmax keypoint tokens, not grid cells
  template <class V>
  void visit(V& v) {
    v("image_size", image_size);
    v("channels", channels);
    v("widths", widths);
    v("blocks_per_stage", blocks_per_stage);
    v("groups", groups);
    v("keypoints", keypoints);
  }
  void validate() const;
  // A keypoint token is the attended feature plus its (x, y).
  std::int64_t output_dim() const { return widths.back() + (keypoints > 0 ? 2 : 0); }
  // The stem halves the image and every stage halves it again.
  std::int64_t grid() const { return image_size >> (1 + widths.size()); }
};

class BasicBlockImpl : public torch::nn::Module {
 public:
  BasicBlockImpl(std::int64_t in, std::int64_t out, std::int64_t stride, std::int64_t groups);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv1_{nullptr}, conv2_{nullptr}, shortcut_{nullptr};
  torch::nn::GroupNorm norm1_{nullptr}, norm2_{nullptr};
};
TORCH_MODULE(BasicBlock);

class ResNetEncoderImpl : public torch::nn::Module {
 public:
  explicit ResNetEncoderImpl(const ResNetConfig& config);
  // images [B, C, H, W] float in [0, 1] -> [B, grid², widths.back()], or with keypoints
  // [B, keypoints, widths.back() + 2].
  torch::Tensor forward(const torch::Tensor& images);
  std::int64_t output_dim() const { return config_.output_dim(); }

 private:
  ResNetConfig config_;
  torch::nn::Conv2d stem_{nullptr};
  torch::nn::GroupNorm stem_norm_{nullptr};
  torch::nn::Sequential stages_{nullptr};
  torch::nn::Conv2d keypoint_logits_{nullptr};  // 1×1: one attention map per keypoint
  torch::Tensor keypoint_log_temperature_;      // learned sharpness of the maps
};
TORCH_MODULE(ResNetEncoder);

// The spatial softmax: features [B, C, h, w], logits [B, K, h, w] -> [B, K, C + 2], each row the
// softmax-weighted feature and expected (x, y), x across the width, both in [-1, 1] (cell
// centres).
torch::Tensor spatial_softmax_keypoints(const torch::Tensor& features, const torch::Tensor& logits);

}  // namespace vla::nn
