#include "vla/policy/normalizer.h"

#include "vla/core/error.h"

namespace vla::policy {

NormMode parse_norm_mode(const std::string& name) {
  if (name == "mean_std") return NormMode::kMeanStd;
  if (name == "min_max") return NormMode::kMinMax;
  if (name == "quantile") return NormMode::kQuantile;
  throw_bad_config("normalization must be mean_std, min_max or quantile, got '" + name + "'");
}

std::string to_string(NormMode mode) {
  switch (mode) {
    case NormMode::kMeanStd:
      return "mean_std";
    case NormMode::kMinMax:
      return "min_max";
    case NormMode::kQuantile:
      return "quantile";
  }
  return "mean_std";
}

NormalizerImpl::NormalizerImpl(std::int64_t dim, NormMode mode) : dim_(dim), mode_(mode) {
  // Identity until fitted: mean 0, std 1, bounds ±1.
  mean = register_buffer("mean", torch::zeros({dim}));
  std = register_buffer("std", torch::ones({dim}));
  min = register_buffer("min", -torch::ones({dim}));
  max = register_buffer("max", torch::ones({dim}));
  q01 = register_buffer("q01", -torch::ones({dim}));
  q99 = register_buffer("q99", torch::ones({dim}));
}

void NormalizerImpl::fit(const torch::Tensor& samples) {
  if (samples.size(-1) != dim_) {
    throw_invalid_argument("normalizer: samples have " + std::to_string(samples.size(-1)) +
                           " dimensions, expected " + std::to_string(dim_));
  }
  torch::Tensor x = samples.reshape({-1, dim_}).to(torch::kFloat);
  if (x.size(0) == 0) throw_invalid_argument("normalizer: no samples to fit");
  torch::NoGradGuard g;
  mean.copy_(x.mean(0));
  std.copy_(x.size(0) > 1 ? x.std(0) : torch::ones({dim_}));
  min.copy_(std::get<0>(x.min(0)));
  max.copy_(std::get<0>(x.max(0)));
  q01.copy_(torch::quantile(x, 0.01, 0));
  q99.copy_(torch::quantile(x, 0.99, 0));
}

std::pair<torch::Tensor, torch::Tensor> NormalizerImpl::bounds() const {
  return mode_ == NormMode::kMinMax ? std::make_pair(min, max) : std::make_pair(q01, q99);
}

torch::Tensor NormalizerImpl::normalize(const torch::Tensor& x) const {
  if (mode_ == NormMode::kMeanStd) return (x - mean) / std.clamp_min(1e-6);
  auto [lo, hi] = bounds();
  // A constant dimension (hi == lo) maps to 0 instead of dividing by zero.
  return 2.0 * (x - lo) / (hi - lo).clamp_min(1e-8) - 1.0;
}

torch::Tensor NormalizerImpl::unnormalize(const torch::Tensor& x) const {
  if (mode_ == NormMode::kMeanStd) return x * std.clamp_min(1e-6) + mean;
  auto [lo, hi] = bounds();
  return (x + 1.0) * 0.5 * (hi - lo).clamp_min(1e-8) + lo;
}

}  // namespace vla::policy
