#include "vla/train/rl/obs_normalizer.h"

#include "vla/core/error.h"

namespace vla::train::rl {
namespace {

// Keeps std > 0 for observations that never change (a constant command flag).
constexpr double kVarianceFloor = 1e-8;

torch::Tensor find_state(const std::map<std::string, torch::Tensor>& tensors,
                         const std::string& key, std::int64_t numel, const std::string& source) {
  const auto it = tensors.find(key);
  if (it == tensors.end()) throw_bad_file(source + ": tensor '" + key + "' is missing");
  if (it->second.numel() != numel) {
    throw_bad_file(source + ": tensor '" + key + "' has " + std::to_string(it->second.numel()) +
                   " elements, expected " + std::to_string(numel));
  }
  return it->second.to(torch::kFloat64).reshape({numel});
}

}  // namespace

ObsNormalizer::ObsNormalizer(int dim, double clip)
    : clip_(clip),
      mean_(torch::zeros({dim}, torch::kFloat64)),
      var_(torch::ones({dim}, torch::kFloat64)) {
  refresh_f32();
}

void ObsNormalizer::update(const torch::Tensor& raw) {
  torch::NoGradGuard no_grad;
  const double n = static_cast<double>(raw.size(0));
  if (n == 0) return;
  const torch::Tensor x = raw.to(torch::kFloat64);
  const torch::Tensor batch_mean = x.mean(0);
  const torch::Tensor batch_var = x.var(0, /*unbiased=*/false);
  if (count_ == 0) {
    mean_ = batch_mean;
    var_ = batch_var;
  } else {
    const double total = count_ + n;
    const torch::Tensor delta = batch_mean - mean_;
    mean_ = mean_ + delta * (n / total);
    // Sum of squared deviations of both parts plus the spread between their means.
    var_ = (var_ * count_ + batch_var * n + delta.square() * (count_ * n / total)) / total;
  }
  count_ += n;
  refresh_f32();
}

torch::Tensor ObsNormalizer::normalize(const torch::Tensor& raw) const {
  return ((raw - mean_f32_) / std_f32_).clamp(-clip_, clip_);
}

void ObsNormalizer::refresh_f32() {
  mean_f32_ = mean_.to(torch::kFloat32);
  std_f32_ = (var_ + kVarianceFloor).sqrt().to(torch::kFloat32);
}

safetensors::NamedTensors ObsNormalizer::state(const std::string& prefix) const {
  return {{prefix + "mean", mean_},
          {prefix + "var", var_},
          {prefix + "count", torch::full({1}, count_, torch::kFloat64)}};
}

void ObsNormalizer::load_state(const std::map<std::string, torch::Tensor>& tensors,
                               const std::string& prefix, const std::string& source) {
  mean_ = find_state(tensors, prefix + "mean", mean_.numel(), source).clone();
  var_ = find_state(tensors, prefix + "var", var_.numel(), source).clone();
  count_ = find_state(tensors, prefix + "count", 1, source).item<double>();
  refresh_f32();
}

}  // namespace vla::train::rl
