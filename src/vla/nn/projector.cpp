#include "vla/nn/projector.h"

namespace vla::nn {

ProjectorImpl::ProjectorImpl(std::int64_t in_dim, std::int64_t out_dim, std::int64_t hidden_dim) {
  const std::int64_t h = hidden_dim > 0 ? hidden_dim : out_dim;
  linear_1 = register_module("linear_1", Linear(in_dim, h));
  linear_2 = register_module("linear_2", Linear(h, out_dim));
}

torch::Tensor ProjectorImpl::forward(const torch::Tensor& x) {
  return linear_2->forward(torch::gelu(linear_1->forward(x)));
}

}  // namespace vla::nn
