// MLP projector from an encoder's feature width to the language model's width:
// Linear -> GELU -> Linear (LLaVA / SmolVLM style; seed 003 uses it for audio too).
#pragma once

#include <torch/torch.h>

#include "vla/nn/linear.h"

namespace vla::nn {

class ProjectorImpl : public torch::nn::Module {
 public:
  ProjectorImpl(std::int64_t in_dim, std::int64_t out_dim, std::int64_t hidden_dim = 0);  // 0 = out
  torch::Tensor forward(const torch::Tensor& x);  // [..., in] -> [..., out]
  Linear linear_1{nullptr}, linear_2{nullptr};
};
TORCH_MODULE(Projector);

}  // namespace vla::nn
