#include "vla/nn/rope.h"

#include "vla/core/error.h"

namespace vla::nn {

torch::Tensor apply_rope(const torch::Tensor& x, const torch::Tensor& positions, double theta) {
  const std::int64_t dh = x.size(-1);
  if (dh % 2 != 0)
    throw_invalid_argument("RoPE needs an even head dimension, got " + std::to_string(dh));
  const std::int64_t half = dh / 2;
  auto opts = x.options();
  torch::Tensor inv_freq =
      torch::pow(theta, -torch::arange(0, half, opts) * (2.0 / static_cast<double>(dh)));
  torch::Tensor freqs = positions.to(x.scalar_type()).unsqueeze(-1) * inv_freq;  // [B, T, half]
  torch::Tensor cos = torch::cos(freqs).unsqueeze(1);                            // [B, 1, T, half]
  torch::Tensor sin = torch::sin(freqs).unsqueeze(1);
  torch::Tensor x1 = x.narrow(-1, 0, half);
  torch::Tensor x2 = x.narrow(-1, half, half);
  return torch::cat({x1 * cos - x2 * sin, x2 * cos + x1 * sin}, -1);
}

}  // namespace vla::nn
