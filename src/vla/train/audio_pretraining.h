// Stage 0 of seed 003's audio pathway: the audio encoder pretrained as a multi-label classifier
// on the sound corpus (the seed's DyMN comes pretrained on AudioSet; here the corpus plays
// AudioSet's part), then frozen by the stages after it.
//
// `vla audio pretrain --config configs/audio/encoder.yaml --out DIR` writes DIR/:
//   classifier.safetensors  encoder.* and head.* weights
//   config.json             {"encoder": AudioEncoderConfig, "corpus": ..., "classes": [names]}
//   metrics.json            held-out scores (below), parameter count, steps/s
//   loss.png                training loss by step
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vla/nn/audio_encoder.h"
#include "vla/train/audio_clips.h"

namespace vla::train {

struct AudioPretrainConfig {
  nn::AudioEncoderConfig encoder;
  AudioCorpusConfig corpus;
  std::int64_t train_clips = 6000;  // rendered once, then sampled with gain augmentation
  std::int64_t eval_clips = 512;    // per held-out split
  std::int64_t steps = 1500;
  std::int64_t batch_size = 64;
  double lr = 2e-3;
  double weight_decay = 0.01;
  std::int64_t warmup_steps = 100;  // then cosine to 5 % of lr
  double gain_jitter_db = 6.0;      // each training clip scaled by ±this (uniform in dB)
  std::int64_t log_every = 50;
  std::int64_t threads = 2;
  std::int64_t seed = 0;
  template <class V>
  void visit(V& v) {
    v("encoder", encoder);
    v("corpus", corpus);
    v("train_clips", train_clips);
    v("eval_clips", eval_clips);
    v("steps", steps);
    v("batch_size", batch_size);
    v("lr", lr);
    v("weight_decay", weight_decay);
    v("warmup_steps", warmup_steps);
    v("gain_jitter_db", gain_jitter_db);
    v("log_every", log_every);
    v("threads", threads);
    v("seed", seed);
  }
  void validate() const;  // throws kBadConfig naming the field
};

// Multi-label scores of a classifier on one split.
struct ClassifierScores {
  double mean_average_precision = 0.0;  // mean over classes present in the split
  double exact_match = 0.0;             // predicted set (logit > 0) == label set
  double single_top1 = 0.0;             // clips with one label: argmax is that label
  std::int64_t clips = 0, single_clips = 0;
};

ClassifierScores score_classifier(nn::AudioClassifier& model, const ClipPool& pool,
                                  std::int64_t batch_size = 64);

struct AudioPretrainResult {
  std::int64_t parameters = 0;
  double final_loss = 0.0;
  double steps_per_s = 0.0;
  ClassifierScores held_out_clips, held_out_combinations;
};

AudioPretrainResult pretrain_audio_encoder(const AudioPretrainConfig& config,
                                           const std::filesystem::path& out);

// A pretrained encoder directory, loaded and frozen (eval mode, no gradients).
struct PretrainedAudioEncoder {
  nn::AudioEncoderConfig config;
  nn::AudioEncoder encoder{nullptr};
  std::vector<std::string> classes;
  AudioCorpusConfig corpus;
};
PretrainedAudioEncoder load_audio_encoder(const std::filesystem::path& dir);

}  // namespace vla::train
