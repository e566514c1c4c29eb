// FiLM: feature-wise linear modulation of features by a conditioning vector (InstructVLA uses it
// to condition visual features on language / latent actions):
//   y = x · (1 + γ(c)) + β(c),   γ, β = Linear(c)
// γ and β start at zero, so a fresh FiLM is the identity and does not disturb a trained encoder.
#pragma once

#include <torch/torch.h>

#include "vla/nn/linear.h"

namespace vla::nn {

class FilmImpl : public torch::nn::Module {
 public:
  FilmImpl(std::int64_t cond_dim, std::int64_t feature_dim);
  // x [B, N, F] (or [B, F]); cond [B, cond_dim] -> same shape as x.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& cond);
  Linear proj{nullptr};  // cond -> [γ, β]

 private:
  std::int64_t feature_dim_;
};
TORCH_MODULE(Film);

}  // namespace vla::nn
