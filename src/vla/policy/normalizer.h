// Per-dimension normalization of actions and robot state, with the statistics kept as module
// buffers so they are saved in model.safetensors next to the weights they belong to
// ("<name>.mean", ".std", ".min", ".max", ".q01", ".q99").
//   mean_std:  (x − mean) / std                         (flow, diffusion)
//   min_max:   2 (x − min) / (max − min) − 1  → [−1, 1]  (token bins, OpenVLA "bounds")
//   quantile:  same with the 1st / 99th percentiles        (OpenVLA "bounds_q99"; outliers clip)
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>

namespace vla::policy {

enum class NormMode { kMeanStd, kMinMax, kQuantile };
NormMode parse_norm_mode(const std::string& name);  // "mean_std" | "min_max" | "quantile"
std::string to_string(NormMode mode);

class NormalizerImpl : public torch::nn::Module {
 public:
  NormalizerImpl(std::int64_t dim, NormMode mode);

  // Fits the statistics to samples [N, D] (or [..., D]; leading axes are flattened).
  void fit(const torch::Tensor& samples);
  torch::Tensor normalize(const torch::Tensor& x) const;    // [..., D]
  torch::Tensor unnormalize(const torch::Tensor& x) const;  // [..., D]
  NormMode mode() const { return mode_; }
  std::int64_t dim() const { return dim_; }

  torch::Tensor mean, std, min, max, q01, q99;  // [D] buffers

 private:
  std::pair<torch::Tensor, torch::Tensor> bounds() const;
  std::int64_t dim_;
  NormMode mode_;
};
TORCH_MODULE(Normalizer);

}  // namespace vla::policy
