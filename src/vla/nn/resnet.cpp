#include "vla/nn/resnet.h"

#include "vla/core/error.h"

namespace vla::nn {

void ResNetConfig::validate() const {
  if (widths.empty()) throw_bad_config("resnet.widths must not be empty");
  for (auto w : widths) {
    if (w <= 0 || groups <= 0 || w % groups != 0) {
      throw_bad_config("resnet.groups (" + std::to_string(groups) + ") must divide every width");
    }
  }
  if (blocks_per_stage <= 0) throw_bad_config("resnet.blocks_per_stage must be positive");
  if (keypoints < 0 || keypoints > 256) throw_bad_config("resnet.keypoints must be in 0..256");
  if (grid() <= 0 || (image_size % (1 << (1 + widths.size()))) != 0) {
    throw_bad_config("resnet: image_size " + std::to_string(image_size) +
                     " must be divisible by 2^" + std::to_string(1 + widths.size()));
  }
}

namespace {
torch::nn::Conv2d conv3x3(std::int64_t in, std::int64_t out, std::int64_t stride) {
  return torch::nn::Conv2d(
      torch::nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false));
}
}  // namespace

BasicBlockImpl::BasicBlockImpl(std::int64_t in, std::int64_t out, std::int64_t stride,
                               std::int64_t groups) {
  conv1_ = register_module("conv1", conv3x3(in, out, stride));
  norm1_ = register_module("norm1", torch::nn::GroupNorm(groups, out));
  conv2_ = register_module("conv2", conv3x3(out, out, 1));
  norm2_ = register_module("norm2", torch::nn::GroupNorm(groups, out));
  if (stride != 1 || in != out) {
    shortcut_ = register_module(
        "shortcut",
        torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 1).stride(stride).bias(false)));
  }
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor h = torch::relu(norm1_->forward(conv1_->forward(x)));
  h = norm2_->forward(conv2_->forward(h));
  return torch::relu(h + (shortcut_ ? shortcut_->forward(x) : x));
}

ResNetEncoderImpl::ResNetEncoderImpl(const ResNetConfig& config) : config_(config) {
  config_.validate();
  stem_ = register_module("stem", conv3x3(config_.channels, config_.widths.front(), 2));
  stem_norm_ =
      register_module("stem_norm", torch::nn::GroupNorm(config_.groups, config_.widths.front()));
  stages_ = register_module("stages", torch::nn::Sequential());
  std::int64_t in = config_.widths.front();
  for (auto w : config_.widths) {
    for (std::int64_t b = 0; b < config_.blocks_per_stage; ++b) {
      stages_->push_back(BasicBlock(in, w, b == 0 ? 2 : 1, config_.groups));
      in = w;
    }
  }
  if (config_.keypoints > 0) {
    keypoint_logits_ = register_module(
        "keypoint_logits", torch::nn::Conv2d(torch::nn::Conv2dOptions(in, config_.keypoints, 1)));
    keypoint_log_temperature_ = register_parameter("keypoint_log_temperature", torch::zeros({1}));
  }
}

torch::Tensor spatial_softmax_keypoints(const torch::Tensor& features,
                                        const torch::Tensor& logits) {
  const std::int64_t h = features.size(2), w = features.size(3);
  const auto opts = features.options();
  // Cell centres: (i + 0.5) / n · 2 − 1.
  const torch::Tensor xs = (torch::arange(w, opts) + 0.5) / static_cast<double>(w) * 2.0 - 1.0;
  const torch::Tensor ys = (torch::arange(h, opts) + 0.5) / static_cast<double>(h) * 2.0 - 1.0;
  const torch::Tensor grid_x = xs.repeat({h});                    // [h·w], x varies fastest
  const torch::Tensor grid_y = ys.repeat_interleave(w);           // [h·w]
  const torch::Tensor p = torch::softmax(logits.flatten(2), -1);  // [B, K, h·w]
  const torch::Tensor feat = torch::matmul(p, features.flatten(2).transpose(1, 2));  // [B, K, C]
  const torch::Tensor x = torch::matmul(p, grid_x.unsqueeze(-1));                    // [B, K, 1]
  const torch::Tensor y = torch::matmul(p, grid_y.unsqueeze(-1));
  return torch::cat({feat, x, y}, -1);
}

torch::Tensor ResNetEncoderImpl::forward(const torch::Tensor& images) {
  if (images.dim() != 4 || images.size(1) != config_.channels) {
    throw_invalid_argument("ResNet expects images [B, " + std::to_string(config_.channels) +
                           ", H, W], got " + c10::str(images.sizes()));
  }
  torch::Tensor x = torch::relu(stem_norm_->forward(stem_->forward(images * 2.0 - 1.0)));
  x = stages_->forward(x);
  if (keypoint_logits_) {
    const torch::Tensor logits = keypoint_logits_->forward(x) * keypoint_log_temperature_.exp();
    return spatial_softmax_keypoints(x, logits);
  }
  return x.flatten(2).transpose(1, 2);  // [B, h·w, C]
}

}  // namespace vla::nn
