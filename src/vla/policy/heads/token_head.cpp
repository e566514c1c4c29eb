#include "vla/policy/heads/token_head.h"

#include "vla/core/error.h"
#include "vla/core/rng_torch.h"
#include "vla/nn/attention_mask.h"

namespace vla::policy {

void TokenConfig::validate() const {
  if (bins < 2 || bins > 65536)
    throw_bad_config("policy.token.bins must be in [2, 65536], got " + std::to_string(bins));
  if (temperature < 0) throw_bad_config("policy.token.temperature must be >= 0");
  if (!(first_step_weight > 0) || first_step_weight > 1000) {
    throw_bad_config("policy.token.first_step_weight must be in (0, 1000], got " +
                     std::to_string(first_step_weight));
  }
}

TokenHead::TokenHead(const TokenConfig& config, const nn::LlamaConfig& backbone,
                     std::int64_t horizon, std::int64_t action_dim)
    : config_(config), horizon_(horizon), action_dim_(action_dim) {
  config_.validate();
  const std::int64_t w = backbone.hidden_size;
  action_embed_ = register_module("action_embed", torch::nn::Embedding(config_.bins, w));
  slot_embed_ = register_module("slot_embed", torch::nn::Embedding(horizon * action_dim, w));
  begin_ = register_parameter("begin", torch::randn({w}, scoped_torch_generator()) * 0.02);
  action_lm_head_ = register_module("action_lm_head", nn::Linear(w, config_.bins, false));
  torch::NoGradGuard g;
  action_embed_->weight.normal_(0, 0.02, scoped_torch_generator());  // Policy::create's seed
  slot_embed_->weight.normal_(0, 0.02, scoped_torch_generator());
}

torch::Tensor TokenHead::tokenize(const torch::Tensor& actions) const {
  const double k = static_cast<double>(config_.bins);
  return ((actions.clamp(-1.0, 1.0) + 1.0) * (k / 2.0)).floor().clamp(0, k - 1).to(torch::kLong);
}

torch::Tensor TokenHead::detokenize(const torch::Tensor& bins) const {
  const double k = static_cast<double>(config_.bins);
  return (bins.to(torch::kFloat) + 0.5) * (2.0 / k) - 1.0;
}

std::pair<double, double> TokenHead::quantization_error(const torch::Tensor& actions) const {
  torch::Tensor a = actions.clamp(-1.0, 1.0);
  torch::Tensor err = (a - detokenize(tokenize(a))).abs();
  return {err.max().item<double>(), err.mean().item<double>()};
}

torch::Tensor TokenHead::embed_inputs(const torch::Tensor& bins) {
  // Input j is the token before target j: [begin, tok_0, …, tok_{N−2}] plus the embedding of
  // the (step, dimension) slot target j belongs to.
  const std::int64_t b = bins.size(0), n = bins.size(1);
  torch::Tensor prev = action_embed_->forward(bins.narrow(1, 0, n - 1));
  torch::Tensor x = torch::cat({begin_.view({1, 1, -1}).expand({b, 1, -1}), prev}, 1);
  return x + slot_embed_->weight.narrow(0, 0, n).unsqueeze(0);
}

torch::Tensor TokenHead::loss(const HeadContext& ctx, const torch::Tensor& actions) {
  if (ctx.backbone == nullptr)
    throw_invalid_argument("token head needs the backbone in its context");
  const std::int64_t b = actions.size(0);
  torch::Tensor bins = tokenize(actions).reshape({b, -1});  // [B, H·D], step-major
  const std::int64_t n = bins.size(1);
  torch::Tensor pos = ctx.suffix_positions(n);
  torch::Tensor mask = nn::suffix_mask(ctx.prefix_kv.key_valid, n, /*causal=*/true);
  torch::Tensor h =
      ctx.backbone->forward_embeds(embed_inputs(bins), pos, mask, &ctx.prefix_kv, nullptr);
  torch::Tensor logits = action_lm_head_->forward(h);
  if (config_.first_step_weight == 1.0) {
    return torch::nn::functional::cross_entropy(logits.reshape({-1, config_.bins}),
                                                bins.reshape({-1}));
  }
  namespace F = torch::nn::functional;
  torch::Tensor per_token = F::cross_entropy(logits.reshape({-1, config_.bins}), bins.reshape({-1}),
                                             F::CrossEntropyFuncOptions().reduction(torch::kNone))
                                .view({b, n});
  torch::Tensor weight = torch::ones({n});
  weight.narrow(0, 0, action_dim_).fill_(config_.first_step_weight);
  return (per_token * weight).sum(1).mean() / weight.sum();
}

torch::Tensor TokenHead::sample(const HeadContext& ctx, std::int64_t n,
                                c10::optional<at::Generator> generator) {
  if (ctx.backbone == nullptr)
    throw_invalid_argument("token head needs the backbone in its context");
  HeadContext c = ctx.batch() == n ? ctx : ctx.expand(n);
  nn::KVCache cache = c.prefix_kv;
  torch::Tensor valid = c.prefix_kv.key_valid;
  const std::int64_t total = horizon_ * action_dim_;
  torch::Tensor x = begin_.view({1, 1, -1}).expand({n, 1, -1});
  std::vector<torch::Tensor> out;
  out.reserve(static_cast<std::size_t>(total));
  for (std::int64_t j = 0; j < total; ++j) {
    torch::Tensor input = x + slot_embed_->weight[j];
    torch::Tensor pos = c.suffix_positions(1, j);
    torch::Tensor mask = nn::suffix_mask(valid, 1, true);
    torch::Tensor h = ctx.backbone->forward_embeds(input, pos, mask, &cache, &cache);
    valid = torch::cat({valid, torch::ones({n, 1}, torch::kBool)}, 1);
    torch::Tensor logits = action_lm_head_->forward(h.squeeze(1));  // [n, K]
    torch::Tensor tok;
    if (config_.temperature <= 0) {
      tok = logits.argmax(-1);
    } else {
      tok =
          torch::multinomial(torch::softmax(logits / config_.temperature, -1), 1, false, generator)
              .squeeze(1);
    }
    out.push_back(tok);
    x = action_embed_->forward(tok).unsqueeze(1);
  }
  return detokenize(torch::stack(out, 1)).view({n, horizon_, action_dim_});
}

torch::Tensor TokenHead::sample_recompute(const std::function<HeadContext()>& encode) {
  const std::int64_t total = horizon_ * action_dim_;
  torch::Tensor bins = torch::zeros({1, total}, torch::kLong);
  for (std::int64_t j = 0; j < total; ++j) {
    HeadContext ctx = encode();
    if (ctx.backbone == nullptr || ctx.batch() != 1)
      throw_invalid_argument(
          "token head: sample_recompute needs a batch-1 context with its backbone");
    const std::int64_t n = j + 1;  // inputs: begin + the j tokens decoded so far
    torch::Tensor pos = ctx.suffix_positions(n);
    torch::Tensor mask = nn::suffix_mask(ctx.prefix_kv.key_valid, n, /*causal=*/true);
    torch::Tensor h = ctx.backbone->forward_embeds(embed_inputs(bins.narrow(1, 0, n)), pos, mask,
                                                   &ctx.prefix_kv, nullptr);
    bins[0][j] = action_lm_head_->forward(h.select(1, j)).argmax(-1).item<std::int64_t>();
  }
  return detokenize(bins).view({1, horizon_, action_dim_});
}

}  // namespace vla::policy
