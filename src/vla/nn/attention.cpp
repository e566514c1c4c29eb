#include "vla/nn/attention.h"

#include <cmath>

#include "vla/core/error.h"
#include "vla/nn/rope.h"
#include "vla/nn/training_ops.h"

namespace vla::nn {

KVCache KVCache::expand(std::int64_t n) const {
  KVCache out;
  for (const auto& l : layers) {
    out.layers.push_back({l.key.expand({n, -1, -1, -1}), l.value.expand({n, -1, -1, -1})});
  }
  if (key_valid.defined()) out.key_valid = key_valid.expand({n, -1});
  return out;
}

AttentionImpl::AttentionImpl(const AttentionOptions& o) : options_(o) {
  const std::int64_t dh = o.resolved_head_dim();
  if (o.num_heads <= 0 || o.num_kv_heads <= 0 || o.num_heads % o.num_kv_heads != 0) {
    throw_invalid_argument("Attention: num_kv_heads (" + std::to_string(o.num_kv_heads) +
                           ") must divide num_heads (" + std::to_string(o.num_heads) + ")");
  }
  if (dh <= 0) throw_invalid_argument("Attention: head_dim must be positive");
  q_proj = register_module("q_proj", Linear(o.hidden_size, o.num_heads * dh, o.bias));
  k_proj = register_module("k_proj", Linear(o.hidden_size, o.num_kv_heads * dh, o.bias));
  v_proj = register_module("v_proj", Linear(o.hidden_size, o.num_kv_heads * dh, o.bias));
  o_proj = register_module("o_proj", Linear(o.num_heads * dh, o.hidden_size, o.bias));
  fuse_weights({q_proj.get(), k_proj.get(), v_proj.get()});
}

void fuse_weights(std::initializer_list<LinearImpl*> linears) {
  // Parameters keep their identity (set_data), so optimizers, checkpoints and copy_-based
  // loading see them as before; only their storage becomes one buffer.
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> parts;
  for (LinearImpl* l : linears) parts.push_back(l->weight.detach());
  torch::Tensor fused = torch::cat(parts, 0);
  std::int64_t row = 0;
  for (LinearImpl* l : linears) {
    const std::int64_t n = l->weight.size(0);
    l->weight.set_data(fused.narrow(0, row, n));
    row += n;
  }
}

torch::Tensor grouped_attention(const torch::Tensor& q, const torch::Tensor& k,
                                const torch::Tensor& v, const torch::Tensor& mask) {
  const std::int64_t b = q.size(0), h = q.size(1), t = q.size(2), dh = q.size(3);
  const std::int64_t hkv = k.size(1), s = k.size(2);
  const std::int64_t g = h / hkv;
  // Fold the query heads of one group into the time axis so one matmul serves the group: no
  // repeat of K/V.
  torch::Tensor qg = (q * (1.0 / std::sqrt(static_cast<double>(dh)))).reshape({b, hkv, g * t, dh});
  torch::Tensor scores = torch::matmul(qg, k.transpose(2, 3));  // [B, Hkv, G·T, S]
  if (mask.defined()) {
    // [B, T, S] -> [B, 1, 1, T, S] broadcast over kv heads and the group.
    torch::Tensor m = mask.unsqueeze(1).unsqueeze(1);
    scores =
        scores.view({b, hkv, g, t, s}).masked_fill(m.logical_not(), -1e30).view({b, hkv, g * t, s});
  }
  torch::Tensor probs = torch::softmax(scores, -1);
  return torch::matmul(probs, v).view({b, h, t, dh});
}

namespace {

// The cache's keys/values followed by this step's [B, Hkv, T, Dh] (just this step's without one).
LayerKV with_past(const LayerKV* past, torch::Tensor k, torch::Tensor v) {
  if (past == nullptr || past->empty()) return {std::move(k), std::move(v)};
  return {torch::cat({past->key, k}, 2), torch::cat({past->value, v}, 2)};
}

void check_mask_covers(const torch::Tensor& mask, const torch::Tensor& keys) {
  if (mask.defined() && mask.size(-1) != keys.size(2)) {
    throw_invalid_argument("Attention: mask covers " + std::to_string(mask.size(-1)) +
                           " keys but there are " + std::to_string(keys.size(2)));
  }
}

}  // namespace

bool fused_training_applies(const LinearImpl& l) {
  return fused_training() && torch::GradMode::is_enabled() && !l.has_adapter() &&
         l.weight.scalar_type() == torch::kFloat && l.weight.device().is_cpu() &&
         (!l.bias.defined() || l.bias.scalar_type() == torch::kFloat);
}

torch::Tensor AttentionImpl::forward_fused(const torch::Tensor& x, const torch::Tensor& positions,
                                           const LayerKV* past, const torch::Tensor& mask,
                                           LayerKV* present) {
  const std::int64_t b = x.size(0), t = x.size(1);
  const std::int64_t h = options_.num_heads, hkv = options_.num_kv_heads;
  const std::int64_t dh = options_.resolved_head_dim();
  // q/k/v as one product (one backward product per operand too), split into heads with RoPE.
  torch::Tensor w = fused_weight({q_proj->weight, k_proj->weight, v_proj->weight});
  torch::Tensor bias;
  if (q_proj->bias.defined()) bias = fused_weight({q_proj->bias, k_proj->bias, v_proj->bias});
  torch::Tensor qkv = torch::nn::functional::linear(x, w, bias);
  torch::Tensor cos, sin;
  if (options_.use_rope) std::tie(cos, sin) = rope_tables(positions, dh, options_.rope_theta);
  Heads heads = split_heads_fused(qkv, h, hkv, dh, cos, sin);
  LayerKV kv = with_past(past, heads.k, heads.v);
  check_mask_covers(mask, kv.key);
  torch::Tensor m = mask;
  if (m.defined() && m.dim() == 2) m = m.unsqueeze(0);
  torch::Tensor out =
      attention_fused(heads.q, kv.key, kv.value, m, 1.0 / std::sqrt(static_cast<double>(dh)));
  if (present != nullptr) *present = std::move(kv);
  return o_proj->forward(out.transpose(1, 2).reshape({b, t, h * dh}));
}

LayerKV AttentionImpl::project_kv(const torch::Tensor& x, const torch::Tensor& positions,
                                  const LayerKV* past) {
  const std::int64_t b = x.size(0), t = x.size(1);
  const std::int64_t hkv = options_.num_kv_heads, dh = options_.resolved_head_dim();
  if (x.dim() == 3 && x.scalar_type() == torch::kFloat && x.device().is_cpu() &&
      (!options_.use_rope || positions.defined()) && fused_training_applies(*k_proj) &&
      fused_training_applies(*v_proj)) {
    // k/v as one product and one head split (no query heads), as forward_fused does.
    torch::Tensor bias;
    if (k_proj->bias.defined()) bias = fused_weight({k_proj->bias, v_proj->bias});
    torch::Tensor kv =
        torch::nn::functional::linear(x, fused_weight({k_proj->weight, v_proj->weight}), bias);
    torch::Tensor cos, sin;
    if (options_.use_rope) std::tie(cos, sin) = rope_tables(positions, dh, options_.rope_theta);
    Heads heads = split_heads_fused(kv, 0, hkv, dh, cos, sin);
    return with_past(past, heads.k, heads.v);
  }
  // The same ops as forward()'s eager keys/values.
  torch::Tensor k = k_proj->forward(x).view({b, t, hkv, dh}).transpose(1, 2);
  torch::Tensor v = v_proj->forward(x).view({b, t, hkv, dh}).transpose(1, 2);
  if (options_.use_rope) k = apply_rope(k, positions, options_.rope_theta);
  return with_past(past, k, v);
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& positions,
                                     const LayerKV* past, const torch::Tensor& mask,
                                     LayerKV* present) {
  if (x.dim() == 3 && x.scalar_type() == torch::kFloat && x.device().is_cpu() &&
      (!mask.defined() || mask.dim() <= 3) && (!options_.use_rope || positions.defined()) &&
      fused_training_applies(*q_proj) && fused_training_applies(*k_proj) &&
      fused_training_applies(*v_proj) && fused_training_applies(*o_proj)) {
    return forward_fused(x, positions, past, mask, present);
  }
  const std::int64_t b = x.size(0), t = x.size(1);
  const std::int64_t h = options_.num_heads, hkv = options_.num_kv_heads;
  const std::int64_t dh = options_.resolved_head_dim();
  torch::Tensor q = q_proj->forward(x).view({b, t, h, dh}).transpose(1, 2);
  torch::Tensor k = k_proj->forward(x).view({b, t, hkv, dh}).transpose(1, 2);
  torch::Tensor v = v_proj->forward(x).view({b, t, hkv, dh}).transpose(1, 2);
  if (options_.use_rope) {
    q = apply_rope(q, positions, options_.rope_theta);
    k = apply_rope(k, positions, options_.rope_theta);
  }
  LayerKV kv = with_past(past, k, v);
  check_mask_covers(mask, kv.key);
  torch::Tensor out = grouped_attention(q, kv.key, kv.value, mask);
  if (present != nullptr) *present = std::move(kv);
  return o_proj->forward(out.transpose(1, 2).reshape({b, t, h * dh}));
}

}  // namespace vla::nn
