#include "vla/nn/inverted_residual.h"

#include <algorithm>

namespace vla::nn {

SqueezeExcitationImpl::SqueezeExcitationImpl(std::int64_t channels, std::int64_t squeezed) {
  reduce_ =
      register_module("reduce", torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, squeezed, 1)));
  expand_ =
      register_module("expand", torch::nn::Conv2d(torch::nn::Conv2dOptions(squeezed, channels, 1)));
}

torch::Tensor SqueezeExcitationImpl::forward(const torch::Tensor& x) {
  torch::Tensor s = x.mean({2, 3}, /*keepdim=*/true);
  s = torch::sigmoid(expand_->forward(torch::silu(reduce_->forward(s))));
  return x * s;
}

InvertedResidualImpl::InvertedResidualImpl(std::int64_t in, std::int64_t out, std::int64_t stride,
                                           std::int64_t expansion, std::int64_t groups)
    : residual_(stride == 1 && in == out) {
  const std::int64_t hidden = in * expansion;
  using torch::nn::Conv2dOptions;
  if (expansion != 1) {  // expansion 1 has no 1×1 expand (MobileNetV2's first bottleneck)
    expand_ =
        register_module("expand", torch::nn::Conv2d(Conv2dOptions(in, hidden, 1).bias(false)));
    expand_norm_ = register_module("expand_norm", torch::nn::GroupNorm(groups, hidden));
  }
  depthwise_ = register_module(
      "depthwise",
      torch::nn::Conv2d(
          Conv2dOptions(hidden, hidden, 3).stride(stride).padding(1).groups(hidden).bias(false)));
  depthwise_norm_ = register_module("depthwise_norm", torch::nn::GroupNorm(groups, hidden));
  // MobileNetV3 squeezes to a quarter of the expanded width.
  se_ = register_module("se", SqueezeExcitation(hidden, std::max<std::int64_t>(8, hidden / 4)));
  project_ =
      register_module("project", torch::nn::Conv2d(Conv2dOptions(hidden, out, 1).bias(false)));
  project_norm_ = register_module("project_norm", torch::nn::GroupNorm(groups, out));
}

torch::Tensor InvertedResidualImpl::forward(const torch::Tensor& x) {
  torch::Tensor h = expand_ ? torch::silu(expand_norm_->forward(expand_->forward(x))) : x;
  h = torch::silu(depthwise_norm_->forward(depthwise_->forward(h)));
  h = project_norm_->forward(project_->forward(se_->forward(h)));
  return residual_ ? h + x : h;
}

}  // namespace vla::nn
