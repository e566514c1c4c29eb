// Shared helpers of the policy tests: a tiny backbone, a fixed prefix context, a small trained
// tokenizer, and a training loop.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <string>
#include <vector>

#include "../../bench/harness/tiny_configs.h"
#include "vla/core/error.h"
#include "vla/core/json_command.h"
#include "vla/nn/attention_mask.h"
#include "vla/nn/llama.h"
#include "vla/policy/heads/action_head.h"
#include "vla/policy/policy_config.h"
#include "vla/text/bpe_trainer.h"

namespace vla::policy::testing {

// The tiny configs live in bench/harness/tiny_configs.h (shared with the benchmark).
using bench::tiny_backbone;
using bench::tiny_policy_config;

// A batch-1 context from a fixed random prefix of p tokens (no gradient into the backbone).
inline HeadContext fixed_context(nn::LlamaForCausalLM& lm, std::int64_t p = 3,
                                 std::uint64_t seed = 0) {
  torch::NoGradGuard g;
  torch::manual_seed(seed);
  torch::Tensor x = torch::randn({1, p, lm->config().hidden_size});
  torch::Tensor pos = torch::arange(p, torch::kLong).unsqueeze(0);
  torch::Tensor valid = torch::ones({1, p}, torch::kBool);
  HeadContext ctx;
  ctx.prefix = lm->forward_embeds(
      x, pos, nn::block_attention_mask(torch::zeros({1, p}, torch::kLong), valid), nullptr,
      &ctx.prefix_kv);
  ctx.prefix_kv.key_valid = valid;
  ctx.backbone = lm.get();
  return ctx;
}

// Adam; with `decay` the learning rate falls linearly to 0 (memorisation tests end calmer).
inline void train(const std::vector<torch::nn::Module*>& modules, int steps, double lr,
                  const std::function<torch::Tensor(int)>& loss_at, bool decay = false) {
  std::vector<torch::Tensor> params;
  for (auto* m : modules) {
    for (auto& p : m->parameters()) {
      if (p.requires_grad()) params.push_back(p);
    }
  }
  torch::optim::Adam opt(params, torch::optim::AdamOptions(lr));
  for (int i = 0; i < steps; ++i) {
    if (decay) {
      static_cast<torch::optim::AdamOptions&>(opt.param_groups()[0].options())
          .lr(lr * (1.0 - double(i) / steps));
    }
    torch::Tensor loss = loss_at(i);
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
}

inline void train(torch::nn::Module& module, int steps, double lr,
                  const std::function<torch::Tensor(int)>& loss_at) {
  train(std::vector<torch::nn::Module*>{&module}, steps, lr, loss_at);
}

// The message of the vla::Error that `validate()` of `config` throws, or "<no error>": a recipe's
// bad value must be named by its key (policy.<head>.<field>).
template <class Config>
std::string validation_error(const Config& config) {
  try {
    config.validate();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

// A byte-level BPE trained on command texts and instructions (vla::text's trainer).
inline std::string command_tokenizer_json() {
  std::vector<std::string> corpus;
  for (int i = 0; i < 40; ++i) {
    JsonCommand m{JsonCommand::Kind::kMove, 0.25 * i, 0, false};
    JsonCommand r{JsonCommand::Kind::kRotate, 0, 10.0 * (i % 4 + 1), i % 2 == 0};
    corpus.push_back(m.to_json_text());
    corpus.push_back(r.to_json_text());
    corpus.push_back("go to the red ball");
    corpus.push_back("find the medical kit and move to it");
  }
  text::BpeTrainerConfig cfg;
  cfg.vocab_size = 300;
  cfg.special_tokens = {"<|endoftext|>"};
  return text::train_bpe_tokenizer_json(corpus, cfg);
}

// command_tokenizer_json(), trained once per test binary.
inline const std::string& cached_command_tokenizer_json() {
  static const std::string json = command_tokenizer_json();
  return json;
}

}  // namespace vla::policy::testing
