#include "vla/policy/heads/action_expert.h"

#include <cmath>

#include "vla/core/error.h"
#include "vla/core/rng_torch.h"
#include "vla/nn/attention_mask.h"
#include "vla/nn/blas.h"

namespace vla::policy {

void ExpertConfig::validate() const {
  if (hidden_size <= 0 || intermediate_size <= 0 || num_layers < 0) {
    throw_bad_config(
        "head.expert sizes must be positive (hidden_size, intermediate_size, num_layers)");
  }
}

torch::Tensor time_embedding(const torch::Tensor& t, std::int64_t dim) {
  const std::int64_t half = dim / 2;
  torch::Tensor freqs =
      torch::exp(-std::log(10000.0) * torch::arange(half, t.options()) / static_cast<double>(half));
  torch::Tensor a = (t * 1000.0).unsqueeze(-1) * freqs;
  return torch::cat({torch::sin(a), torch::cos(a)}, -1);
}

ActionExpertImpl::ActionExpertImpl(const ExpertConfig& config, const nn::LlamaConfig& backbone,
                                   std::int64_t horizon, std::int64_t action_dim)
    : config_(config), backbone_layers_(backbone.num_layers), horizon_(horizon) {
  config_.validate();
  const std::int64_t w = config_.hidden_size;
  nn::AttentionOptions a = backbone.attention();
  a.head_dim = a.resolved_head_dim();  // keep the backbone's head size at the expert's width
  a.hidden_size = w;
  const std::int64_t layers = config_.num_layers ? config_.num_layers : backbone.num_layers;
  action_in_proj_ = register_module("action_in_proj", nn::Linear(action_dim, w));
  time_mlp_in_ = register_module("action_time_mlp_in", nn::Linear(2 * w, w));
  time_mlp_out_ = register_module("action_time_mlp_out", nn::Linear(w, w));
  auto list = register_module("layers", torch::nn::ModuleList());
  for (std::int64_t i = 0; i < layers; ++i) {
    layers_.push_back(nn::DecoderLayer(a, config_.intermediate_size, backbone.rms_norm_eps));
    list->push_back(layers_.back());
  }
  norm_ = register_module("norm", nn::RMSNorm(w, backbone.rms_norm_eps));
  action_out_proj_ = register_module("action_out_proj", nn::Linear(w, action_dim));
  step_embed_ =
      register_parameter("step_embed", torch::randn({horizon, w}, scoped_torch_generator()) * 0.02);
}

ActionExpertImpl::Prepared ActionExpertImpl::prepare(const HeadContext& ctx,
                                                     std::int64_t horizon) const {
  Prepared p;
  p.positions = ctx.suffix_positions(horizon);
  p.mask = nn::suffix_mask(ctx.prefix_kv.key_valid, horizon, /*causal=*/false);
  const std::int64_t half = config_.hidden_size / 2;
  p.freqs = torch::exp(-std::log(10000.0) * torch::arange(half, torch::kFloat) /
                       static_cast<double>(half));
  p.kernel = horizon == horizon_ && kernel_supported(ctx);
  if (!p.kernel) return p;
  const std::int64_t b = ctx.batch(), w = config_.hidden_size;
  const nn::AttentionOptions& a = layers_.front()->self_attn->options();
  const std::int64_t dh = a.resolved_head_dim(), half_dh = dh / 2;
  p.batch = b;
  const torch::Tensor pos = p.positions.to(torch::kLong).contiguous();
  p.cos.resize(static_cast<std::size_t>(b * horizon * half_dh));
  p.sin.resize(p.cos.size());
  for (std::int64_t r = 0; r < b; ++r) {
    nn::rope_table(pos.data_ptr<std::int64_t>() + (pos.size(0) == 1 ? 0 : r) * horizon, horizon, dh,
                   a.rope_theta, p.cos.data() + r * horizon * half_dh,
                   p.sin.data() + r * horizon * half_dh);
  }
  p.mask_rows = p.mask.to(torch::kBool).contiguous();
  p.x.resize(static_cast<std::size_t>(horizon * w));
  p.in.resize(static_cast<std::size_t>(horizon * 2 * w));
  p.hid.resize(static_cast<std::size_t>(horizon * w));
  p.out = torch::empty({b, horizon, action_out_proj_->out_features()}, torch::kFloat);
  return p;
}

bool ActionExpertImpl::kernel_supported(const HeadContext& ctx) const {
  if (torch::GradMode::is_enabled() || layers_.empty() || config_.hidden_size % 2 != 0) {
    return false;
  }
  auto plain = [](const torch::Tensor& t) {
    return t.defined() && t.scalar_type() == torch::kFloat && t.device().is_cpu() &&
           t.is_contiguous();
  };
  for (const nn::Linear& l : {action_in_proj_, time_mlp_in_, time_mlp_out_, action_out_proj_}) {
    if (!plain(l->weight) || !plain(l->bias) || (l->has_adapter() && !l->merged())) return false;
  }
  if (!plain(step_embed_) || !plain(norm_->weight)) return false;
  for (const auto& layer : layers_)
    if (!nn::kernel_supports(*layer)) return false;
  for (const auto& kv : ctx.prefix_kv.layers)
    if (!nn::kv_rows_supported(kv)) return false;
  return static_cast<std::int64_t>(ctx.prefix_kv.layers.size()) == backbone_layers_;
}

torch::Tensor ActionExpertImpl::forward(const HeadContext& ctx, const torch::Tensor& actions,
                                        const torch::Tensor& time) {
  Prepared prepared = prepare(ctx, actions.size(1));
  return forward(ctx, actions, time, prepared);
}

namespace {
// y[rows, N] = x[rows, K] · Wᵀ + bias (+ add [rows, N] when given), W [N, K] row-major.
void linear_rows(const float* x, std::int64_t rows, const nn::LinearImpl& l, float* y,
                 std::int64_t ldy, const float* add = nullptr) {
  const std::int64_t n = l.out_features(), k = l.in_features();
  const float* b = l.bias.data_ptr<float>();
  for (std::int64_t r = 0; r < rows; ++r) {
    for (std::int64_t j = 0; j < n; ++j) y[r * ldy + j] = b[j] + (add ? add[r * n + j] : 0.0f);
  }
  nn::gemm_rm(true, rows, n, k, 1.0f, x, k, l.weight.data_ptr<float>(), k, 1.0f, y, ldy);
}
}  // namespace

void ActionExpertImpl::forward_kernel(const HeadContext& ctx, const torch::Tensor& actions,
                                      const torch::Tensor& time, Prepared& p) {
  const std::int64_t b = actions.size(0), h = horizon_, w = config_.hidden_size;
  const std::int64_t d = action_out_proj_->out_features(), half = w / 2;
  const nn::AttentionOptions& ao = layers_.front()->self_attn->options();
  const std::int64_t half_dh = ao.resolved_head_dim() / 2;
  const float* freqs = p.freqs.data_ptr<float>();
  const float* tv = time.data_ptr<float>();
  const std::int64_t le = static_cast<std::int64_t>(layers_.size());
  const std::int64_t mask_row = p.mask_rows.stride(1);
  for (std::int64_t r = 0; r < b; ++r) {
    float* in = p.in.data();
    float* x = p.x.data();
    // π0's action-time MLP: in = [action_in_proj(a), sin/cos(1000 τ · f)], x = out(silu(in(..))).
    linear_rows(actions.data_ptr<float>() + r * h * d, h, *action_in_proj_, in, 2 * w);
    const float tt = tv[r] * 1000.0f;
    for (std::int64_t i = 0; i < half; ++i) {
      const float ang = tt * freqs[i];
      const float sv = std::sin(ang), cv = std::cos(ang);
      for (std::int64_t k = 0; k < h; ++k) {
        in[k * 2 * w + w + i] = sv;
        in[k * 2 * w + w + half + i] = cv;
      }
    }
    float* hid = p.hid.data();
    linear_rows(in, h, *time_mlp_in_, hid, w);
    for (std::int64_t i = 0; i < h * w; ++i) hid[i] = hid[i] / (1.0f + std::exp(-hid[i]));
    linear_rows(hid, h, *time_mlp_out_, x, w, step_embed_.data_ptr<float>());
    const bool* mask =
        p.mask_rows.data_ptr<bool>() + (p.mask_rows.size(0) == 1 ? 0 : r) * p.mask_rows.stride(0);
    for (std::int64_t i = 0; i < le; ++i) {
      const auto& past = ctx.prefix_kv.layers[static_cast<std::size_t>(i * backbone_layers_ / le)];
      nn::decoder_layer_kernel(*layers_[static_cast<std::size_t>(i)], x, h,
                               p.cos.data() + r * h * half_dh, p.sin.data() + r * h * half_dh,
                               nn::kv_rows(past, r), mask, mask_row, nullptr, p.workspace);
    }
    nn::rms_norm_rows(x, h, w, norm_->weight.data_ptr<float>(), norm_->eps(), hid);
    linear_rows(hid, h, *action_out_proj_, p.out.data_ptr<float>() + r * h * d, d);
  }
}

torch::Tensor ActionExpertImpl::forward(const HeadContext& ctx, const torch::Tensor& actions,
                                        const torch::Tensor& time, Prepared& prepared) {
  const std::int64_t b = actions.size(0), h = actions.size(1);
  if (h != horizon_) {
    throw_invalid_argument("action expert: chunk has " + std::to_string(h) + " steps, expected " +
                           std::to_string(horizon_));
  }
  if (static_cast<std::int64_t>(ctx.prefix_kv.layers.size()) != backbone_layers_) {
    throw_invalid_argument("action expert: context has " +
                           std::to_string(ctx.prefix_kv.layers.size()) +
                           " cached layers, backbone has " + std::to_string(backbone_layers_));
  }
  if (prepared.kernel && b == prepared.batch && !torch::GradMode::is_enabled() &&
      actions.scalar_type() == torch::kFloat && actions.is_contiguous() &&
      actions.size(2) == action_out_proj_->out_features() && time.scalar_type() == torch::kFloat &&
      time.is_contiguous() && time.numel() == b) {
    forward_kernel(ctx, actions, time, prepared);
    return prepared.out;
  }
  // π0: fuse action and time per token with an MLP (swish) rather than adding them.
  torch::Tensor a = action_in_proj_->forward(actions);
  // Same values as time_embedding(time, hidden_size), with the frequencies precomputed.
  torch::Tensor ang = (time.to(torch::kFloat) * 1000.0).unsqueeze(-1) * prepared.freqs;
  torch::Tensor te =
      torch::cat({torch::sin(ang), torch::cos(ang)}, -1).unsqueeze(1).expand({b, h, -1});
  torch::Tensor x =
      time_mlp_out_->forward(torch::silu(time_mlp_in_->forward(torch::cat({a, te}, -1)))) +
      step_embed_;
  const std::int64_t le = static_cast<std::int64_t>(layers_.size());
  for (std::int64_t i = 0; i < le; ++i) {
    const auto& past = ctx.prefix_kv.layers[static_cast<std::size_t>(i * backbone_layers_ / le)];
    x = layers_[static_cast<std::size_t>(i)]->forward(x, prepared.positions, &past, prepared.mask,
                                                      nullptr);
  }
  return action_out_proj_->forward(norm_->forward(x));
}

}  // namespace vla::policy
