// JSON command head (seed 001): the backbone itself writes the command text after the prefix,
// one tokenizer token at a time, with its own embedding and LM head. Decoding is constrained by
// CommandGrammar: at every step the logits of tokens that would leave the grammar are masked, so
// every finished sample parses into a valid JsonCommand. Decoding stops when the grammar's final
// state is reached (the language is finite, so it always does; no end-of-text token is needed).
// Greedy (temperature 0) or temperature sampling; k samples + majority vote (seed 001 §4.5).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vla/policy/heads/action_head.h"
#include "vla/policy/heads/command_grammar.h"
#include "vla/policy/json_command.h"
#include "vla/text/tokenizer.h"

namespace vla::policy {

struct JsonHeadConfig {
  double temperature = 0.0;  // 0 = greedy
  std::int64_t samples = 1;  // k; > 1 = majority vote over k samples
  // Training-loss weight of the decision tokens (see JsonCommandHead::decision_mask) relative to
  // the template tokens; 1 = the plain per-token mean. A command is ~20 tokens of which only a
  // few carry the choice (move / rotate, the digits, the side): in the plain mean they are a few
  // percent of the gradient, and a from-scratch VLM learns the fixed template long before it
  // learns to look at the image for them.
  double decision_weight = 1.0;
  // How the k samples pick the command act() returns: "signature" (seed 001 §4.5:
  // majority_vote) or "median_distance" (median_distance_vote: the same choice of action, but a
  // move's distance is the samples' median rather than one draw).
  std::string vote = "signature";
  template <class V>
  void visit(V& v) {
    v("temperature", temperature);
    v("samples", samples);
    v("decision_weight", decision_weight);
    v("vote", vote);
  }
  void validate() const;
};

class JsonCommandHead : public ActionHead {
 public:
  JsonCommandHead(const JsonHeadConfig& config, const nn::LlamaConfig& backbone,
                  std::shared_ptr<const text::Tokenizer> tokenizer);

  // targets: command token ids [B, T] int64 padded with −1 (see encode_targets). The mean
  // next-token cross-entropy over the tokens, decision tokens weighted by decision_weight.
  torch::Tensor loss(const HeadContext& context, const torch::Tensor& targets) override;
  // [n, 1, 2] = (distance m, signed angle rad) of n constrained samples at the config temperature.
  torch::Tensor sample(const HeadContext& context, std::int64_t n,
                       c10::optional<at::Generator> generator) override;
  std::string kind() const override { return "json"; }
  std::int64_t horizon() const override { return 1; }
  std::int64_t action_dim() const override { return 2; }

  // n constrained texts from a batch-1 context; temperature 0 = greedy.
  std::vector<std::string> generate(const HeadContext& context, std::int64_t n, double temperature,
                                    c10::optional<at::Generator> generator);
  // Greedy constrained decoding without a KV cache: before every token the prefix is encoded
  // again (`encode` returns a fresh batch-1 context) and the whole suffix so far is re-run. The
  // baseline the cached generate() is measured against; same text as generate(ctx, 1, 0, {}).
  std::string generate_recompute(const std::function<HeadContext()>& encode);
  // k samples + majority vote: the chosen command and its text.
  std::pair<JsonCommand, std::string> decide(const HeadContext& context,
                                             c10::optional<at::Generator> generator);

  // Command texts -> [B, T] int64 ids padded with −1.
  torch::Tensor encode_targets(const std::vector<std::string>& commands) const;
  // [B, T] bool for targets as encode_targets makes them: true where the token spells a
  // character at which the grammar has a choice (the action name's first letter, every digit
  // and number end, true / false) — the tokens that carry the decision; false for the fixed
  // template and for padding. Throws kInvalidArgument if a row is not a command prefix.
  torch::Tensor decision_mask(const torch::Tensor& targets) const;
  const JsonHeadConfig& config() const { return config_; }

 private:
  JsonHeadConfig config_;
  std::shared_ptr<const text::Tokenizer> tokenizer_;
  CommandGrammar grammar_;
  std::unique_ptr<TokenMask> mask_;
  torch::Tensor allowed_;        // [states, V] bool
  torch::Tensor next_state_;     // [states, V] int64 (−1 = reject)
  torch::Tensor begin_;          // [W] "start of command" input
  std::vector<bool> branching_;  // per grammar state: more than one character continues it
};

}  // namespace vla::policy
