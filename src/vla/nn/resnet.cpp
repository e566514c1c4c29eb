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
}

torch::Tensor ResNetEncoderImpl::forward(const torch::Tensor& images) {
  if (images.dim() != 4 || images.size(1) != config_.channels) {
    throw_invalid_argument("ResNet expects images [B, " + std::to_string(config_.channels) +
                           ", H, W], got " + c10::str(images.sizes()));
  }
  torch::Tensor x = torch::relu(stem_norm_->forward(stem_->forward(images * 2.0 - 1.0)));
  x = stages_->forward(x);
  return x.flatten(2).transpose(1, 2);  // [B, h·w, C]
}

}  // namespace vla::nn
