#include "vla/nn/film.h"

#include "vla/core/error.h"

namespace vla::nn {

FilmImpl::FilmImpl(std::int64_t cond_dim, std::int64_t feature_dim) : feature_dim_(feature_dim) {
  proj = register_module("proj", Linear(cond_dim, 2 * feature_dim));
  torch::NoGradGuard no_grad;
  proj->weight.zero_();
  proj->bias.zero_();
}

torch::Tensor FilmImpl::forward(const torch::Tensor& x, const torch::Tensor& cond) {
  if (x.size(-1) != feature_dim_) {
    throw_invalid_argument("FiLM: features have width " + std::to_string(x.size(-1)) +
                           ", expected " + std::to_string(feature_dim_));
  }
  torch::Tensor gb = proj->forward(cond);  // [B, 2F]
  torch::Tensor gamma = gb.narrow(-1, 0, feature_dim_);
  torch::Tensor beta = gb.narrow(-1, feature_dim_, feature_dim_);
  if (x.dim() == 3) {
    gamma = gamma.unsqueeze(1);
    beta = beta.unsqueeze(1);
  }
  return x * (1.0 + gamma) + beta;
}

}  // namespace vla::nn
