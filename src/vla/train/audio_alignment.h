// Stage 1 of seed 003 (§3.2.1): align the frozen audio encoder with a language model.
//
// `vla audio align --config configs/audio/align.yaml --out DIR` runs, in order:
//   1. text LM: a byte-level BPE tokenizer and a small Llama trained on the corpus's captions
//      (every template, random label sets). No pretrained LM can be downloaded here, so this
//      stands in for SmolLM2: a model that already writes captions before it can hear;
//   2. alignment: projector (+ <audio> tokens) and LoRA on q/v trained with
//      L = contrastive_weight · symmetric InfoNCE (normalised embeddings, learned temperature)
//        + generation_weight · caption cross-entropy after [audio] + anchor ("The sound of");
//      the encoder and the LM's own weights stay frozen;
//   3. evaluation on held-out clips and held-out class combinations: in-batch Recall@1/@5
//      (batch 64), positive/negative cosine histograms, a PCA of audio vs text embeddings,
//      generated captions next to their labels.
// DIR/ gets tokenizer.json, model.safetensors, config.json, metrics.json, loss.png and per
// held-out split <split>_cosines.png, _pca.png, _captions.md. model.safetensors holds what a
// policy with `use_audio` takes over (train recipe `transfer: {from: DIR, modules:
// [audio_encoder, audio_prefix, backbone]}` with `tokenizer.path: DIR/tokenizer.json`): the
// encoder as audio_encoder.*, the prefix as audio_prefix.*, the LM with its LoRA merged as
// backbone.*. The instructions of `instruction_datasets` join the text LM's corpus and the
// tokenizer, so the policy's instructions are words this LM knows.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vla/nn/audio_prefix.h"
#include "vla/nn/llama.h"
#include "vla/nn/lora.h"
#include "vla/train/audio_clips.h"

namespace vla::train {

struct AudioAlignConfig {
  std::string encoder = "runs/audio_encoder";  // a `vla audio pretrain` directory
  AudioCorpusConfig corpus;                    // clips for alignment (same corpus as the encoder)
  std::int64_t vocab_size = 512;
  nn::LlamaConfig lm;
  std::int64_t text_captions = 20000;             // captions the text LM trains on
  std::vector<std::string> instruction_datasets;  // episode datasets whose instructions join it
  std::int64_t lm_steps = 1200;
  double lm_lr = 2e-3;
  nn::AudioPrefixConfig prefix;
  nn::LoraConfig lora;  // rank 0 = LM frozen without adapters (an ablation)
  std::int64_t train_clips = 6000;
  std::int64_t eval_clips = 1024;  // per held-out split; a multiple of 64 keeps every clip
  std::int64_t steps = 1500;
  std::int64_t batch_size = 64;
  double lr = 1e-3;
  double weight_decay = 0.01;
  std::int64_t warmup_steps = 100;
  double contrastive_weight = 1.0;
  double generation_weight = 1.0;
  std::string anchor = "The sound of";
  std::int64_t log_every = 50;
  std::int64_t threads = 2;
  std::int64_t seed = 0;

  AudioAlignConfig();  // the small default LM and LoRA r 8 / alpha 16 on q_proj, v_proj
  template <class V>
  void visit(V& v) {
    v("encoder", encoder);
    v("corpus", corpus);
    v("vocab_size", vocab_size);
    v("lm", lm);
    v("text_captions", text_captions);
    v("instruction_datasets", instruction_datasets);
    v("lm_steps", lm_steps);
    v("lm_lr", lm_lr);
    v("prefix", prefix);
    v("lora", lora);
    v("train_clips", train_clips);
    v("eval_clips", eval_clips);
    v("steps", steps);
    v("batch_size", batch_size);
    v("lr", lr);
    v("weight_decay", weight_decay);
    v("warmup_steps", warmup_steps);
    v("contrastive_weight", contrastive_weight);
    v("generation_weight", generation_weight);
    v("anchor", anchor);
    v("log_every", log_every);
    v("threads", threads);
    v("seed", seed);
  }
  void validate() const;  // throws kBadConfig naming the field
};

struct AlignmentSplitScores {
  double recall_at_1 = 0.0, recall_at_5 = 0.0;
  double positive_cosine_mean = 0.0, negative_cosine_mean = 0.0;
  double caption_label_recall = 0.0;     // labels whose phrase the generated caption names
  double caption_label_precision = 0.0;  // named phrases that are labels
  std::int64_t queries = 0;
};

struct AudioAlignResult {
  double text_lm_loss = 0.0;
  double final_loss = 0.0;
  double steps_per_s = 0.0;
  std::int64_t trainable_parameters = 0;
  AlignmentSplitScores held_out_clips, held_out_combinations;
};

AudioAlignResult align_audio(const AudioAlignConfig& config, const std::filesystem::path& out);

}  // namespace vla::train
