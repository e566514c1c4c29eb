#include "vla/policy/heads/action_expert.h"

#include <cmath>

#include "vla/core/error.h"
#include "vla/nn/attention_mask.h"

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
  step_embed_ = register_parameter("step_embed", torch::randn({horizon, w}) * 0.02);
}

ActionExpertImpl::Prepared ActionExpertImpl::prepare(const HeadContext& ctx,
                                                     std::int64_t horizon) const {
  Prepared p;
  p.positions = ctx.suffix_positions(horizon);
  p.mask = nn::suffix_mask(ctx.prefix_kv.key_valid, horizon, /*causal=*/false);
  const std::int64_t half = config_.hidden_size / 2;
  p.freqs = torch::exp(-std::log(10000.0) * torch::arange(half, torch::kFloat) /
                       static_cast<double>(half));
  return p;
}

torch::Tensor ActionExpertImpl::forward(const HeadContext& ctx, const torch::Tensor& actions,
                                        const torch::Tensor& time) {
  return forward(ctx, actions, time, prepare(ctx, actions.size(1)));
}

torch::Tensor ActionExpertImpl::forward(const HeadContext& ctx, const torch::Tensor& actions,
                                        const torch::Tensor& time, const Prepared& prepared) {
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
