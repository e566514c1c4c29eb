// The audio encoder of seed 003 (§3.1.1, DyMN's role): a log-mel front end and a small
// MobileNet-family convolutional network (inverted residual blocks: 1×1 expand, depthwise 3×3,
// squeeze-excitation, 1×1 project) that turns a mono waveform into one embedding per clip and
// one per time frame. Pretrained here as a multi-label classifier on the sound corpus
// (vla/audio/corpus.h), then frozen; the projector (projector.h) maps its embeddings into the
// language model's token space.
//
// Shapes: waves [B, N] float (N samples at sample_rate) -> log-mel [B, 1, T, n_mels] with
// T = 1 + N / hop (centred frames, as vla::audio::log_mel) -> frames [B, T', embed_dim] and
// clip [B, embed_dim] (mean over frames of the last feature map, pooled over frequency).
// GroupNorm, not BatchNorm: the policy runs at batch 1.
//
// Network: log-mel -> (x + 4.5) / 5 (a fixed affine that brings speech-level log-mel, about
// -5..5, near zero mean and unit range; the GroupNorm after the stem removes what is left) ->
// stem conv 3×3 stride 2 to widths[0] channels -> one stage per width, each of blocks_per_stage
// inverted residual blocks (inverted_residual.h) whose first has stride 2 and whose others keep
// the input (residual) -> mean over frequency -> Linear to embed_dim per frame. The network's
// very first block does not expand (MobileNetV2's t = 1 bottleneck): expanding at the stem's
// resolution would cost a quarter of the FLOPs. Every stride-2 conv maps a length L to
// ceil(L / 2), so T' is T halved, rounded up, 1 + widths.size() times (T = 101 for 1 s at
// 16 kHz -> T' = 4; 64 mels -> 2 bands before pooling). Default: 1.42 M parameters, ~52 MFLOP
// per 1 s clip (docs/models.md, "Audio encoder").
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "vla/nn/linear.h"

namespace vla::nn {

struct AudioEncoderConfig {
  std::int64_t sample_rate = 16000;
  std::int64_t n_fft = 512;  // also the Hann window length
  std::int64_t hop = 160;    // 10 ms
  std::int64_t n_mels = 64;
  // One stage per entry: output channels, stride 2 in time and frequency at each stage's start.
  std::vector<std::int64_t> widths = {32, 64, 128, 192};
  std::int64_t blocks_per_stage = 2;
  std::int64_t expansion = 4;  // inverted residual expansion factor
  std::int64_t embed_dim = 256;
  std::int64_t groups = 8;  // GroupNorm groups (must divide every width)
  template <class V>
  void visit(V& v) {
    v("sample_rate", sample_rate);
    v("n_fft", n_fft);
    v("hop", hop);
    v("n_mels", n_mels);
    v("widths", widths);
    v("blocks_per_stage", blocks_per_stage);
    v("expansion", expansion);
    v("embed_dim", embed_dim);
    v("groups", groups);
  }
  void validate() const;  // throws kBadConfig naming the field
};

// Batched log-mel front end: the same numbers as vla::audio::log_mel(clip, n_mels, n_fft, hop)
// (HTK mel, Hann window, centred, ln(max(power, 1e-10))) for whole batches, in torch.
class LogMelImpl : public torch::nn::Module {
 public:
  explicit LogMelImpl(const AudioEncoderConfig& config);
  torch::Tensor forward(const torch::Tensor& waves);  // [B, N] -> [B, 1, T, n_mels]

 private:
  std::int64_t n_fft_, hop_;
  torch::Tensor window_;   // buffer [n_fft], periodic Hann
  torch::Tensor filters_;  // buffer [n_fft / 2 + 1, n_mels], HTK triangles (transposed)
};
TORCH_MODULE(LogMel);

struct AudioEmbedding {
  torch::Tensor clip;    // [B, embed_dim]
  torch::Tensor frames;  // [B, T', embed_dim], T' = T halved (rounded up) 1 + stages times
};

class AudioEncoderImpl : public torch::nn::Module {
 public:
  explicit AudioEncoderImpl(const AudioEncoderConfig& config);
  AudioEmbedding forward(const torch::Tensor& waves);  // waves [B, N]
  const AudioEncoderConfig& config() const { return config_; }

 private:
  AudioEncoderConfig config_;
  LogMel log_mel_{nullptr};
  torch::nn::Conv2d stem_{nullptr};
  torch::nn::GroupNorm stem_norm_{nullptr};
  torch::nn::Sequential stages_{nullptr};
  Linear embed_{nullptr};
};
TORCH_MODULE(AudioEncoder);

// Encoder + a linear multi-label head (one logit per corpus class): the pretraining model.
class AudioClassifierImpl : public torch::nn::Module {
 public:
  AudioClassifierImpl(const AudioEncoderConfig& config, std::int64_t num_classes);
  torch::Tensor forward(const torch::Tensor& waves);  // [B, N] -> logits [B, num_classes]
  AudioEncoder encoder{nullptr};
  Linear head{nullptr};
};
TORCH_MODULE(AudioClassifier);

}  // namespace vla::nn
