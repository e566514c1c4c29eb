// TrainConfig: everything `vla train` reads from a YAML recipe (configs/*.yaml), bound with
// vla::config (visit() lists each field once; unknown keys and bad types name the full key).
//
// A run is a list of stages. Each stage trains the parameters its `trainable` patterns select
// (empty = all), optionally after attaching LoRA adapters, with its own step count, learning
// rate / schedule / batch override and data mix. With no `stages` one implicit stage "train" trains
// everything for `steps` steps on `data.kind` / `data.path`. docs/training.md has the recipes.
//
// Parameter-name patterns (stage.trainable):
//   "re:<regex>"        ECMAScript regex searched in the dotted parameter name
//   "backbone.*.mlp.*"  a glob over the whole name ('*' any characters, '?' one)
//   "vision"            no wildcard: the name itself or everything under it ("vision.")
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vla/nn/lora.h"
#include "vla/policy/policy_config.h"
#include "vla/train/data_config.h"
#include "vla/train/lr_schedule.h"
#include "vla/train/transfer_weights.h"

namespace vla::train {

struct OptimConfig {  // AdamW (decoupled weight decay, applied to matrices only)
  double lr = 3e-4;
  double weight_decay = 0.01;
  std::vector<double> betas = {0.9, 0.999};
  double eps = 1e-8;
  double clip_grad_norm = 1.0;  // 0 = no clipping
  template <class V>
  void visit(V& v) {
    v("lr", lr);
    v("weight_decay", weight_decay);
    v("betas", betas);
    v("eps", eps);
    v("clip_grad_norm", clip_grad_norm);
  }
  void validate() const;
};

struct EmaConfig {
  bool enabled = false;
  double decay = 0.999;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
    v("decay", decay);
  }
  void validate() const;
};

// Where the instruction tokenizer comes from: a tokenizer.json, or (path empty) a byte-level BPE
// trained on the run's training texts (instructions, commands, questions, answers).
struct TokenizerConfig {
  std::string path;
  std::int64_t vocab_size = 512;
  template <class V>
  void visit(V& v) {
    v("path", path);
    v("vocab_size", vocab_size);
  }
  void validate() const;
};

struct StageConfig {
  std::string name;
  std::int64_t steps = 0;
  std::vector<std::string> trainable;   // patterns (header); empty = everything
  double lr = 0.0;                      // 0 = optim.lr
  ScheduleConfig schedule{.kind = ""};  // kind "" = the top-level schedule
  std::int64_t batch_size = 0;          // 0 = the top-level batch_size
  std::int64_t grad_accum = 0;          // 0 = the top-level grad_accum
  nn::LoraConfig lora =
      nn::LoraConfig::disabled();  // rank > 0: adapters attached at the stage start
  // rank > 0: InstructVLA stage 2, a language adapter and gate beside every action adapter
  // (nn::add_language_lora); with empty `trainable` only those train.
  nn::LoraConfig language_lora = nn::LoraConfig::disabled();
  std::vector<DataSourceConfig> data;  // empty = [{data.kind, data.path, 1}]
  template <class V>
  void visit(V& v) {
    v("name", name);
    v("steps", steps);
    v("trainable", trainable);
    v("lr", lr);
    v("schedule", schedule);
    v("batch_size", batch_size);
    v("grad_accum", grad_accum);
    v("lora", lora);
    v("language_lora", language_lora);
    v("data", data);
  }
};

struct TrainConfig {
  policy::PolicyConfig policy;
  TokenizerConfig tokenizer;
  DataConfig data;
  OptimConfig optim;
  ScheduleConfig schedule;
  std::int64_t steps = 1000;  // the implicit stage's length (ignored when stages are given)
  std::int64_t batch_size = 8;
  std::int64_t grad_accum = 1;  // micro-batches per optimizer step
  EmaConfig ema;
  std::int64_t eval_every = 100;        // validation loss every N optimizer steps (0 = only at end)
  std::int64_t checkpoint_every = 500;  // 0 = only at the end
  std::int64_t log_every = 10;
  int keep_checkpoints = 2;  // older step_* directories are removed
  std::uint64_t seed = 0;
  int threads = 2;       // torch intra-op threads
  std::string out = "";  // run directory (`vla train --out` wins)
  // A checkpoint directory to start from (fine-tuning, DAgger rounds): its weights, tokenizer
  // and normalizers replace the fresh ones; its policy config must equal `policy`. Empty = none.
  std::string init = "";
  // Part of another checkpoint's weights for a fresh start (transfer_weights.h), e.g. a nav_flow
  // run's vision encoder for a nav_json run; excludes `init`.
  TransferConfig transfer;
  std::vector<StageConfig> stages;
  // Family LoRA runs (`init` a Qwen2-VL / SmolVLA checkpoint, family_lora_run.h): recompute each
  // decoder layer in backward. libvla's own policies ignore it.
  bool gradient_checkpointing = true;

  template <class V>
  void visit(V& v) {
    v("policy", policy);
    v("tokenizer", tokenizer);
    v("data", data);
    v("optim", optim);
    v("schedule", schedule);
    v("steps", steps);
    v("batch_size", batch_size);
    v("grad_accum", grad_accum);
    v("ema", ema);
    v("eval_every", eval_every);
    v("checkpoint_every", checkpoint_every);
    v("log_every", log_every);
    v("keep_checkpoints", keep_checkpoints);
    v("seed", seed);
    v("threads", threads);
    v("out", out);
    v("init", init);
    v("transfer", transfer);
    v("stages", stages);
    v("gradient_checkpointing", gradient_checkpointing);
  }
  void validate() const;  // cross-field checks; names the key to fix

  // The stages to run: `stages`, or the implicit one; data mixes filled in.
  std::vector<StageConfig> resolved_stages() const;
  std::int64_t total_steps() const;
};

// Loads a recipe: YAML file + "a.b=c" overrides -> validated config (vla::Error kBadConfig).
TrainConfig load_train_config(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace vla::train
