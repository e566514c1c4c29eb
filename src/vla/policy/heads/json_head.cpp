#include "vla/policy/heads/json_head.h"

#include <cmath>

#include "vla/core/error.h"
#include "vla/core/rng_torch.h"
#include "vla/nn/attention_mask.h"
#include "vla/policy/text_decoding.h"

namespace vla::policy {

void JsonHeadConfig::validate() const {
  if (temperature < 0) throw_bad_config("policy.json.temperature must be >= 0");
  if (samples < 1 || samples > 1024)
    throw_bad_config("policy.json.samples must be in [1, 1024], got " + std::to_string(samples));
  if (!(decision_weight > 0) || !std::isfinite(decision_weight)) {
    throw_bad_config("policy.json.decision_weight must be a finite number > 0");
  }
  if (vote != "signature" && vote != "median_distance") {
    throw_bad_config("policy.json.vote must be \"signature\" or \"median_distance\", got \"" +
                     vote + "\"");
  }
}

JsonCommandHead::JsonCommandHead(const JsonHeadConfig& config, const nn::LlamaConfig& backbone,
                                 std::shared_ptr<const text::Tokenizer> tokenizer)
    : config_(config), tokenizer_(std::move(tokenizer)) {
  config_.validate();
  if (!tokenizer_) throw_invalid_argument("JSON command head needs a tokenizer");
  if (static_cast<std::int64_t>(tokenizer_->vocab_size()) > backbone.vocab_size) {
    throw_bad_config("backbone.vocab_size (" + std::to_string(backbone.vocab_size) +
                     ") is smaller than the tokenizer's vocabulary (" +
                     std::to_string(tokenizer_->vocab_size()) + ")");
  }
  mask_ = std::make_unique<TokenMask>(grammar_, *tokenizer_);
  const auto states = static_cast<std::int64_t>(grammar_.num_states());
  const auto v = static_cast<std::int64_t>(mask_->vocab_size());
  std::vector<std::int64_t> table(mask_->table().begin(), mask_->table().end());
  // Ids the backbone has beyond the tokenizer's vocabulary are never allowed.
  next_state_ = torch::full({states, backbone.vocab_size}, -1, torch::kLong);
  next_state_.narrow(1, 0, v).copy_(torch::tensor(table, torch::kLong).view({states, v}));
  allowed_ = next_state_ >= 0;
  begin_ = register_parameter(
      "begin", torch::randn({backbone.hidden_size}, scoped_torch_generator()) * 0.02);
  for (int st = 0; st < grammar_.num_states(); ++st) {
    int continuations = 0;
    for (int c = 0; c < 128; ++c) {
      continuations += grammar_.step(st, static_cast<char>(c)) != CommandGrammar::kReject;
    }
    branching_.push_back(continuations > 1);
  }
}

torch::Tensor JsonCommandHead::decision_mask(const torch::Tensor& targets) const {
  if (targets.dim() != 2) throw_invalid_argument("decision_mask: targets must be [B, T]");
  torch::Tensor ids = targets.to(torch::kLong).contiguous();
  torch::Tensor out = torch::zeros(ids.sizes(), torch::kBool);
  auto a = ids.accessor<std::int64_t, 2>();
  auto m = out.accessor<bool, 2>();
  for (std::int64_t i = 0; i < ids.size(0); ++i) {
    int state = grammar_.start();
    for (std::int64_t j = 0; j < ids.size(1) && a[i][j] >= 0; ++j) {
      const std::string piece = tokenizer_->decode({static_cast<text::TokenId>(a[i][j])});
      for (char ch : piece) {
        if (state == CommandGrammar::kReject) break;
        if (branching_[static_cast<std::size_t>(state)]) m[i][j] = true;
        state = grammar_.step(state, ch);
      }
      if (state == CommandGrammar::kReject) {
        throw_invalid_argument("decision_mask: row " + std::to_string(i) +
                               " is not a JSON command (token " + std::to_string(j) + ")");
      }
    }
  }
  return out;
}

torch::Tensor JsonCommandHead::encode_targets(const std::vector<std::string>& commands) const {
  for (const auto& c : commands) {
    if (!grammar_.accepts(c)) throw_invalid_argument("not a canonical JSON command: " + c);
  }
  return encode_text_targets(*tokenizer_, commands);  // the grammar ends commands: no terminator
}

torch::Tensor JsonCommandHead::loss(const HeadContext& ctx, const torch::Tensor& targets) {
  if (config_.decision_weight == 1.0) return teacher_forced_loss(ctx, begin_, targets);
  torch::Tensor per_token = teacher_forced_token_losses(ctx, begin_, targets);  // [B, T]
  torch::Tensor w = (targets >= 0).to(torch::kFloat);
  w = torch::where(decision_mask(targets), w * config_.decision_weight, w);
  return (per_token * w).sum() / w.sum().clamp_min(1.0);
}

std::vector<std::string> JsonCommandHead::generate(const HeadContext& ctx, std::int64_t n,
                                                   double temperature,
                                                   c10::optional<at::Generator> generator) {
  if (ctx.backbone == nullptr)
    throw_invalid_argument("JSON head needs the backbone in its context");
  HeadContext c = ctx.batch() == n ? ctx : ctx.expand(n);
  nn::KVCache cache = c.prefix_kv;
  torch::Tensor valid = c.prefix_kv.key_valid;
  torch::Tensor state = torch::zeros({n}, torch::kLong);  // grammar start
  std::vector<std::vector<text::TokenId>> out(static_cast<std::size_t>(n));
  torch::Tensor x = begin_.view({1, 1, -1}).expand({n, 1, -1});
  const std::int64_t max_steps = 256;  // the longest command is < 80 characters
  for (std::int64_t step = 0; step < max_steps; ++step) {
    torch::Tensor pos = c.suffix_positions(1, step);
    torch::Tensor h =
        ctx.backbone->forward_embeds(x, pos, nn::suffix_mask(valid, 1, true), &cache, &cache);
    valid = torch::cat({valid, torch::ones({n, 1}, torch::kBool)}, 1);
    torch::Tensor logits = ctx.backbone->logits(h.squeeze(1));  // [n, V]
    torch::Tensor allowed = allowed_.index_select(0, state.clamp_min(0));
    logits = logits.masked_fill(allowed.logical_not(), -std::numeric_limits<float>::infinity());
    torch::Tensor tok =
        temperature <= 0
            ? logits.argmax(-1)
            : torch::multinomial(torch::softmax(logits / temperature, -1), 1, false, generator)
                  .squeeze(1);
    torch::Tensor next = next_state_.index({state.clamp_min(0), tok});
    // Finished rows (state −2) keep decoding padding; their tokens are ignored.
    auto tok_a = tok.accessor<std::int64_t, 1>();
    auto st_a = state.accessor<std::int64_t, 1>();
    auto nx_a = next.accessor<std::int64_t, 1>();
    bool all_done = true;
    for (std::int64_t i = 0; i < n; ++i) {
      if (st_a[i] == -2) continue;
      out[static_cast<std::size_t>(i)].push_back(static_cast<text::TokenId>(tok_a[i]));
      if (nx_a[i] < 0)
        throw Error(ErrorCategory::kInternal, "grammar mask let a rejected token through");
      st_a[i] = grammar_.accepting(static_cast<int>(nx_a[i])) ? -2 : nx_a[i];
      all_done = all_done && st_a[i] == -2;
    }
    if (all_done) break;
    // Finished rows keep a harmless state (0) so mask lookups stay in range.
    x = ctx.backbone->embed(tok.unsqueeze(1));
  }
  std::vector<std::string> texts;
  texts.reserve(out.size());
  for (auto& ids : out) texts.push_back(tokenizer_->decode(ids));
  return texts;
}

torch::Tensor JsonCommandHead::sample(const HeadContext& ctx, std::int64_t n,
                                      c10::optional<at::Generator> generator) {
  auto texts = generate(ctx, n, config_.temperature, generator);
  torch::Tensor out = torch::zeros({n, 1, 2});
  for (std::int64_t i = 0; i < n; ++i) {
    auto cmd = parse_json_command(texts[static_cast<std::size_t>(i)]).command;
    if (!cmd)
      throw Error(ErrorCategory::kInternal, "constrained decoding produced an invalid command");
    auto [d, a] = cmd->signature();
    out[i][0][0] = d;
    out[i][0][1] = a;
  }
  return out;
}

std::pair<JsonCommand, std::string> JsonCommandHead::decide(
    const HeadContext& ctx, c10::optional<at::Generator> generator) {
  const double temp = config_.samples > 1 && config_.temperature <= 0 ? 1.0 : config_.temperature;
  auto texts = generate(ctx, config_.samples, temp, generator);
  std::vector<std::optional<JsonCommand>> cmds;
  for (const auto& t : texts) cmds.push_back(parse_json_command(t).command);
  auto best = config_.vote == "median_distance" ? median_distance_vote(cmds) : majority_vote(cmds);
  if (!best)
    throw Error(ErrorCategory::kInternal, "constrained decoding produced no valid command");
  return {*cmds[*best], texts[*best]};
}

std::string JsonCommandHead::generate_recompute(const std::function<HeadContext()>& encode) {
  std::vector<text::TokenId> out;
  std::int64_t state = 0;  // grammar start
  const std::int64_t max_steps = 256;
  for (std::int64_t step = 0; step < max_steps; ++step) {
    HeadContext ctx = encode();
    if (ctx.backbone == nullptr || ctx.batch() != 1)
      throw_invalid_argument("JSON head: generate_recompute needs a batch-1 context");
    std::vector<std::int64_t> ids(out.begin(), out.end());
    torch::Tensor x = begin_.view({1, 1, -1});
    if (!ids.empty()) {
      torch::Tensor t = torch::tensor(ids, torch::kLong).view({1, -1});
      x = torch::cat({x, ctx.backbone->embed(t)}, 1);
    }
    const std::int64_t n = x.size(1);
    torch::Tensor h = ctx.backbone->forward_embeds(
        x, ctx.suffix_positions(n), nn::suffix_mask(ctx.prefix_kv.key_valid, n, true),
        &ctx.prefix_kv, nullptr);
    torch::Tensor logits = ctx.backbone->logits(h.select(1, n - 1));  // [1, V]
    logits = logits.masked_fill(allowed_[state].logical_not().unsqueeze(0),
                                -std::numeric_limits<float>::infinity());
    const std::int64_t tok = logits.argmax(-1).item<std::int64_t>();
    const std::int64_t next = next_state_[state][tok].item<std::int64_t>();
    if (next < 0)
      throw Error(ErrorCategory::kInternal, "grammar mask let a rejected token through");
    out.push_back(static_cast<text::TokenId>(tok));
    if (grammar_.accepting(static_cast<int>(next))) break;
    state = next;
  }
  return tokenizer_->decode(out);
}

}  // namespace vla::policy
