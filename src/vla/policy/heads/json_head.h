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
  template <class V>
  void visit(V& v) {
    v("temperature", temperature);
    v("samples", samples);
  }
  void validate() const;
};

class JsonCommandHead : public ActionHead {
 public:
  JsonCommandHead(const JsonHeadConfig& config, const nn::LlamaConfig& backbone,
                  std::shared_ptr<const text::Tokenizer> tokenizer);

  // targets: command token ids [B, T] int64 padded with −1 (see encode_targets).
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
  const JsonHeadConfig& config() const { return config_; }

 private:
  JsonHeadConfig config_;
  std::shared_ptr<const text::Tokenizer> tokenizer_;
  CommandGrammar grammar_;
  std::unique_ptr<TokenMask> mask_;
  torch::Tensor allowed_;     // [states, V] bool
  torch::Tensor next_state_;  // [states, V] int64 (−1 = reject)
  torch::Tensor begin_;       // [W] "start of command" input
};

}  // namespace vla::policy
