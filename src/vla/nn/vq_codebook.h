// VqCodebook: vector quantisation of continuous latents against K learned codes of width D
// (VQ-VAE, van den Oord et al. 2017), the bottleneck of the latent action model (seed 004).
//
//   indices   i_n = argmin_k ||z_n − e_k||²                      z [N, D], e [K, D]
//   quantized z + sg[e_i − z]   (straight-through: the value is e_i, the gradient is that of z)
//   codebook  mean ||sg[z] − e_i||²   (moves codes; with EMA reported only, no gradient)
//   commit    β · mean ||z − sg[e_i]||²   (keeps the encoder near its codes)
// means run over all N·D elements. sg = stop-gradient (detach).
//
// EMA codebook (the default, VQ-VAE-2): in training mode every forward updates, per code k,
// with n_k vectors of the batch assigned to it and their sum s_k,
//   N_k ← γ N_k + (1 − γ) n_k,   m_k ← γ m_k + (1 − γ) s_k,
//   e_k = m_k / Ñ_k,   Ñ_k = (N_k + ε) / (Σ_j N_j + K ε) · Σ_j N_j   (Laplace smoothing),
// starting from N_k = 1, m_k = e_k, so a code nobody uses keeps its value instead of decaying
// towards zero. The codebook is then a buffer, not a parameter, so no optimizer touches it.
//
// Dead codes: a code assigned no vector for `dead_after` consecutive training updates is dead.
// With `restart_dead_codes`, each update re-initialises the dead codes from distinct random
// vectors of the current batch (drawn from the codebook's own seeded generator; with replacement
// when there are more dead codes than vectors) and resets their EMA state to N_k = 1, m_k = e_k.
//
// Usage statistics: every forward (training or not) adds its code histogram to usage_counts();
// perplexity = exp(−Σ p_k log p_k) of a histogram is K when all codes are used equally and 1
// when one code takes everything.
#pragma once

#include <torch/torch.h>

#include <cstdint>

namespace vla::nn {

struct VqCodebookOptions {
  std::int64_t num_codes = 16;    // K
  std::int64_t code_dim = 32;     // D
  double commitment_beta = 0.25;  // β
  bool ema = true;                // EMA updates instead of the codebook loss's gradient
  double ema_decay = 0.99;        // γ in [0, 1)
  double ema_epsilon = 1e-5;      // ε ≥ 0, Laplace smoothing of the cluster sizes
  std::int64_t dead_after = 50;   // training updates without an assignment that make a code dead
  bool restart_dead_codes = true;
  std::uint64_t seed = 0;  // initial codes and restart draws

  // Throws vla::Error (invalid argument) naming the field to fix.
  void validate() const;
};

struct VqOutput {
  torch::Tensor quantized;        // [N, D] float, straight-through
  torch::Tensor indices;          // [N] int64, nearest code per row
  torch::Tensor codebook_loss;    // scalar; without gradient when EMA is on
  torch::Tensor commitment_loss;  // scalar, β already applied
  double perplexity = 0.0;        // of this batch's code histogram
  std::int64_t restarted = 0;     // dead codes re-initialised by this forward
  torch::Tensor loss() const { return codebook_loss + commitment_loss; }
};

// exp of the entropy of the histogram `counts` [K] (any non-negative numbers); 0 for an empty one.
double code_perplexity(const torch::Tensor& counts);

class VqCodebookImpl : public torch::nn::Module {
 public:
  explicit VqCodebookImpl(const VqCodebookOptions& options = {});

  // z [N, D] float. In training mode also updates the EMA codebook, the dead-code counters and
  // restarts dead codes (see above); in eval mode changes nothing but usage_counts().
  VqOutput forward(const torch::Tensor& z);
  // Nearest code per row of z [N, D] -> [N] int64; no gradient, no side effects.
  torch::Tensor nearest(const torch::Tensor& z) const;
  // Code vectors of `indices` (any shape, int64) -> [..., D], for decoders that consume tokens.
  // Gradient flows to the codebook when it is a parameter (EMA off).
  torch::Tensor lookup(const torch::Tensor& indices) const;

  torch::Tensor codes() const { return embedding_; }  // [K, D]
  // Codes unused for at least `dead_after` training updates (none right after a restart).
  std::int64_t dead_code_count() const;
  torch::Tensor usage_counts() const { return usage_; }  // [K] float, accumulated assignments
  double accumulated_perplexity() const { return code_perplexity(usage_); }
  void reset_usage();
  const VqCodebookOptions& options() const { return options_; }

 private:
  void ema_update(const torch::Tensor& z, const torch::Tensor& one_hot);
  std::int64_t restart_dead(const torch::Tensor& z);

  VqCodebookOptions options_;
  torch::Tensor embedding_;     // [K, D] "embedding": parameter, or buffer when EMA is on
  torch::Tensor cluster_size_;  // [K] "ema_cluster_size", N_k
  torch::Tensor embed_sum_;     // [K, D] "ema_embed_sum", m_k
  torch::Tensor unused_;        // [K] int64 "unused_updates": consecutive updates without use
  torch::Tensor usage_;         // [K] float "usage_counts"
  at::Generator generator_;
};
TORCH_MODULE(VqCodebook);

}  // namespace vla::nn
