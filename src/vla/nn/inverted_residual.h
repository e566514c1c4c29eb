// The MobileNetV2/V3 inverted residual block (Sandler et al. 2018, Howard et al. 2019): 1×1
// expand to in·expansion channels (none when expansion is 1), depthwise 3×3 (the block's stride),
// squeeze-excitation, 1×1 project back down with no activation (the linear bottleneck), plus the
// input when the shapes match (stride 1 and in == out). GroupNorm after every convolution, so a
// sample's output never depends on the rest of its batch; SiLU activations.
#pragma once

#include <torch/torch.h>

#include <cstdint>

namespace vla::nn {

// Squeeze-excitation: per-channel gates sigmoid(W2 silu(W1 mean_hw(x))), as 1×1 convolutions.
class SqueezeExcitationImpl : public torch::nn::Module {
 public:
  SqueezeExcitationImpl(std::int64_t channels, std::int64_t squeezed);
  torch::Tensor forward(const torch::Tensor& x);  // [B, C, H, W] -> same

 private:
  torch::nn::Conv2d reduce_{nullptr}, expand_{nullptr};
};
TORCH_MODULE(SqueezeExcitation);

class InvertedResidualImpl : public torch::nn::Module {
 public:
  // groups: GroupNorm groups; must divide `out` and in·expansion.
  InvertedResidualImpl(std::int64_t in, std::int64_t out, std::int64_t stride,
                       std::int64_t expansion, std::int64_t groups);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  bool residual_ = false;
  torch::nn::Conv2d expand_{nullptr}, depthwise_{nullptr}, project_{nullptr};
  torch::nn::GroupNorm expand_norm_{nullptr}, depthwise_norm_{nullptr}, project_norm_{nullptr};
  SqueezeExcitation se_{nullptr};
};
TORCH_MODULE(InvertedResidual);

}  // namespace vla::nn
