#include "vla/nn/vq_codebook.h"

#include <cmath>
#include <string>
#include <vector>

#include "vla/core/error.h"
#include "vla/core/rng_torch.h"

namespace vla::nn {

void VqCodebookOptions::validate() const {
  auto fail = [](const std::string& what) { throw_invalid_argument("VqCodebook: " + what); };
  if (num_codes < 1) fail("num_codes must be ≥ 1, got " + std::to_string(num_codes));
  if (code_dim < 1) fail("code_dim must be ≥ 1, got " + std::to_string(code_dim));
  if (commitment_beta < 0.0) fail("commitment_beta must be ≥ 0");
  if (!(ema_decay >= 0.0 && ema_decay < 1.0)) fail("ema_decay must be in [0, 1)");
  if (ema_epsilon < 0.0) fail("ema_epsilon must be ≥ 0");
  if (dead_after < 1) fail("dead_after must be ≥ 1, got " + std::to_string(dead_after));
}

double code_perplexity(const torch::Tensor& counts) {
  torch::Tensor c = counts.detach().to(torch::kDouble).reshape(-1);
  const double total = c.sum().item<double>();
  if (total <= 0.0) return 0.0;
  torch::Tensor p = c / total;
  p = p.masked_select(p > 0);
  return std::exp(-(p * p.log()).sum().item<double>());
}

VqCodebookImpl::VqCodebookImpl(const VqCodebookOptions& options)
    : options_(options), generator_(make_torch_generator(options.seed)) {
  options_.validate();
  const std::int64_t k = options_.num_codes, d = options_.code_dim;
  torch::Tensor initial = torch::randn({k, d}, generator_, torch::kFloat);
  if (options_.ema) {
    embedding_ = register_buffer("embedding", initial);
    cluster_size_ = register_buffer("ema_cluster_size", torch::ones({k}));
    embed_sum_ = register_buffer("ema_embed_sum", initial.clone());
  } else {
    embedding_ = register_parameter("embedding", initial);
  }
  unused_ = register_buffer("unused_updates", torch::zeros({k}, torch::kLong));
  usage_ = register_buffer("usage_counts", torch::zeros({k}));
}

torch::Tensor VqCodebookImpl::nearest(const torch::Tensor& z) const {
  if (z.dim() != 2 || z.size(1) != options_.code_dim) {
    throw_invalid_argument("VqCodebook: expected latents [N, " + std::to_string(options_.code_dim) +
                           "], got " + std::to_string(z.dim()) + " dims of last width " +
                           std::to_string(z.dim() > 0 ? z.size(-1) : 0));
  }
  torch::NoGradGuard no_grad;
  torch::Tensor e = embedding_.detach();
  torch::Tensor zf = z.detach().to(e.dtype());
  // ||z − e||² = ||z||² − 2 z·e + ||e||²; ||z||² is the same for every code, so it is left out.
  torch::Tensor distances = e.pow(2).sum(1).unsqueeze(0) - 2.0 * zf.mm(e.t());
  return distances.argmin(1);
}

torch::Tensor VqCodebookImpl::lookup(const torch::Tensor& indices) const {
  if (indices.scalar_type() != torch::kLong) {
    throw_invalid_argument("VqCodebook: code indices must be int64");
  }
  if (indices.numel() > 0 && (indices.min().item<std::int64_t>() < 0 ||
                              indices.max().item<std::int64_t>() >= options_.num_codes)) {
    throw_invalid_argument("VqCodebook: code indices must be in [0, " +
                           std::to_string(options_.num_codes) + ")");
  }
  std::vector<std::int64_t> shape = indices.sizes().vec();
  shape.push_back(options_.code_dim);
  return embedding_.index_select(0, indices.reshape(-1)).reshape(shape);
}

VqOutput VqCodebookImpl::forward(const torch::Tensor& z) {
  VqOutput out;
  out.indices = nearest(z);
  torch::Tensor q = lookup(out.indices);  // pre-update codes: what this batch was assigned
  out.commitment_loss = options_.commitment_beta * torch::mse_loss(z, q.detach());
  out.codebook_loss =
      options_.ema ? torch::mse_loss(z.detach(), q.detach()) : torch::mse_loss(q, z.detach());
  out.quantized = z + (q - z).detach();
  torch::NoGradGuard no_grad;
  torch::Tensor counts = torch::bincount(out.indices, {}, options_.num_codes).to(torch::kFloat);
  usage_.add_(counts);
  out.perplexity = code_perplexity(counts);
  if (is_training()) {
    torch::Tensor zd = z.detach().to(embedding_.dtype());
    if (options_.ema) ema_update(zd, torch::one_hot(out.indices, options_.num_codes));
    unused_.copy_(torch::where(counts > 0, torch::zeros_like(unused_), unused_ + 1));
    if (options_.restart_dead_codes) out.restarted = restart_dead(zd);
  }
  return out;
}

void VqCodebookImpl::ema_update(const torch::Tensor& z, const torch::Tensor& one_hot) {
  const double decay = options_.ema_decay, eps = options_.ema_epsilon;
  torch::Tensor assign = one_hot.to(z.dtype());  // [N, K]
  cluster_size_.mul_(decay).add_(assign.sum(0), 1.0 - decay);
  embed_sum_.mul_(decay).add_(assign.t().mm(z), 1.0 - decay);
  torch::Tensor total = cluster_size_.sum();
  torch::Tensor smoothed =
      (cluster_size_ + eps) / (total + static_cast<double>(options_.num_codes) * eps) * total;
  embedding_.copy_(embed_sum_ / smoothed.unsqueeze(1));
}

std::int64_t VqCodebookImpl::restart_dead(const torch::Tensor& z) {
  torch::Tensor dead = (unused_ >= options_.dead_after).nonzero().reshape(-1);
  const std::int64_t n_dead = dead.numel(), n = z.size(0);
  if (n_dead == 0 || n == 0) return 0;
  torch::Tensor rows = n_dead <= n
                           ? torch::randperm(n, generator_, torch::kLong).narrow(0, 0, n_dead)
                           : torch::randint(n, {n_dead}, generator_, torch::kLong);
  torch::Tensor fresh = z.index_select(0, rows);
  embedding_.index_copy_(0, dead, fresh);
  if (options_.ema) {
    cluster_size_.index_fill_(0, dead, 1.0);
    embed_sum_.index_copy_(0, dead, fresh);
  }
  unused_.index_fill_(0, dead, 0);
  return n_dead;
}

std::int64_t VqCodebookImpl::dead_code_count() const {
  return (unused_ >= options_.dead_after).sum().item<std::int64_t>();
}

void VqCodebookImpl::reset_usage() {
  torch::NoGradGuard no_grad;
  usage_.zero_();
}

}  // namespace vla::nn
