#include "vla/policy/text_decoding.h"

#include <algorithm>

#include "vla/core/error.h"
#include "vla/nn/attention_mask.h"
#include "vla/text/utf8.h"

namespace vla::policy {

namespace {

// Logits [B, T, V] of the teacher-forced suffix [begin, t_1 … t_{T−1}] after the prefix.
torch::Tensor teacher_forced_logits(const HeadContext& ctx, const torch::Tensor& begin,
                                    const torch::Tensor& targets) {
  if (ctx.backbone == nullptr)
    throw_invalid_argument("text decoding needs the backbone in its context");
  const std::int64_t b = targets.size(0), t = targets.size(1);
  torch::Tensor prev = ctx.backbone->embed(targets.narrow(1, 0, t - 1).clamp_min(0));
  torch::Tensor x = torch::cat({begin.view({1, 1, -1}).expand({b, 1, -1}), prev}, 1);
  torch::Tensor pos = ctx.suffix_positions(t);
  torch::Tensor mask = nn::suffix_mask(ctx.prefix_kv.key_valid, t, /*causal=*/true);
  return ctx.backbone->logits(ctx.backbone->forward_embeds(x, pos, mask, &ctx.prefix_kv, nullptr));
}

}  // namespace

torch::Tensor teacher_forced_token_losses(const HeadContext& ctx, const torch::Tensor& begin,
                                          const torch::Tensor& targets) {
  const std::int64_t b = targets.size(0), t = targets.size(1);
  torch::Tensor logits = teacher_forced_logits(ctx, begin, targets);
  return torch::nn::functional::cross_entropy(
             logits.reshape({b * t, -1}), targets.reshape({-1}),
             torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-1).reduction(
                 torch::kNone))
      .view({b, t});
}

torch::Tensor teacher_forced_loss(const HeadContext& ctx, const torch::Tensor& begin,
                                  const torch::Tensor& targets) {
  const std::int64_t b = targets.size(0), t = targets.size(1);
  torch::Tensor logits = teacher_forced_logits(ctx, begin, targets);
  return torch::nn::functional::cross_entropy(
      logits.reshape({b * t, -1}), targets.reshape({-1}),
      torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-1));
}

torch::Tensor encode_text_targets(const text::Tokenizer& tokenizer,
                                  const std::vector<std::string>& texts, text::TokenId terminator) {
  std::vector<std::vector<text::TokenId>> ids;
  std::size_t longest = 1;
  for (const auto& s : texts) {
    ids.push_back(tokenizer.encode(s, /*parse_special=*/false));
    if (terminator >= 0) ids.back().push_back(terminator);
    if (ids.back().empty()) throw_invalid_argument("empty text target");
    longest = std::max(longest, ids.back().size());
  }
  torch::Tensor out =
      torch::full({static_cast<std::int64_t>(texts.size()), static_cast<std::int64_t>(longest)}, -1,
                  torch::kLong);
  auto a = out.accessor<std::int64_t, 2>();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    for (std::size_t j = 0; j < ids[i].size(); ++j) {
      a[static_cast<std::int64_t>(i)][static_cast<std::int64_t>(j)] = ids[i][j];
    }
  }
  return out;
}

text::TokenId newline_token(const text::Tokenizer& tokenizer) {
  const auto ids = tokenizer.encode("\n", /*parse_special=*/false);
  if (ids.size() != 1) {
    throw_invalid_argument("the tokenizer encodes a newline as " + std::to_string(ids.size()) +
                           " tokens; free-text answers need it as one");
  }
  return ids[0];
}

std::string greedy_text(const HeadContext& ctx, const torch::Tensor& begin,
                        const text::Tokenizer& tokenizer, text::TokenId terminator,
                        std::int64_t max_tokens) {
  if (ctx.backbone == nullptr || ctx.batch() != 1)
    throw_invalid_argument("greedy_text needs a batch-1 context with its backbone");
  torch::NoGradGuard no_grad;
  nn::KVCache cache = ctx.prefix_kv;
  torch::Tensor valid = ctx.prefix_kv.key_valid;
  torch::Tensor x = begin.view({1, 1, -1});
  std::vector<text::TokenId> out;
  for (std::int64_t step = 0; step < max_tokens; ++step) {
    torch::Tensor h = ctx.backbone->forward_embeds(x, ctx.suffix_positions(1, step),
                                                   nn::suffix_mask(valid, 1, true), &cache, &cache);
    valid = torch::cat({valid, torch::ones({1, 1}, torch::kBool)}, 1);
    torch::Tensor logits = ctx.backbone->logits(h.squeeze(1));  // [1, V]
    // Ids beyond the tokenizer's vocabulary (the backbone may be larger) are never emitted.
    logits = logits.narrow(1, 0, static_cast<std::int64_t>(tokenizer.vocab_size()));
    const auto tok = static_cast<text::TokenId>(logits.argmax(-1).item<std::int64_t>());
    if (tok == terminator) break;
    out.push_back(tok);
    x = ctx.backbone->embed(torch::tensor({static_cast<std::int64_t>(tok)}).view({1, 1}));
  }
  // Byte-level tokens can stop mid-character (an undertrained model does): the answer is text
  // for people and JSON reports, so invalid bytes become U+FFFD.
  return text::to_valid_utf8(tokenizer.decode(out));
}

}  // namespace vla::policy
