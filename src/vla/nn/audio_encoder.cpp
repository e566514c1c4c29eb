#include "vla/nn/audio_encoder.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vla/core/error.h"
#include "vla/nn/inverted_residual.h"

namespace vla::nn {
namespace {

void require_positive(const char* name, std::int64_t value) {
  if (value < 1) {
    throw_bad_config(std::string("audio_encoder.") + name + " must be positive, got " +
                     std::to_string(value));
  }
}

void require_divides(const char* name, std::int64_t groups, std::int64_t channels) {
  if (channels % groups != 0) {
    throw_bad_config("audio_encoder.groups (" + std::to_string(groups) + ") must divide " + name +
                     " (" + std::to_string(channels) + ")");
  }
}

double hz_to_mel(double hz) {
  return 2595.0 * std::log10(1.0 + hz / 700.0);
}
double mel_to_hz(double mel) {
  return 700.0 * (std::pow(10.0, mel / 2595.0) - 1.0);
}

// The filterbank of vla::audio::log_mel (spectrogram.cpp), duplicated because nn must not
// depend on audio: n_mels triangles evenly spaced on the HTK mel scale from 0 to rate / 2; a
// filter narrower than a bin takes the bin nearest its centre. Returned as [bins, n_mels].
torch::Tensor mel_filterbank(std::int64_t n_mels, std::int64_t n_fft, std::int64_t rate) {
  const std::int64_t bins = n_fft / 2 + 1;
  const double top = hz_to_mel(static_cast<double>(rate) / 2.0);
  std::vector<double> edges(static_cast<std::size_t>(n_mels + 2));
  for (std::int64_t m = 0; m < n_mels + 2; ++m) {
    edges[m] = mel_to_hz(top * static_cast<double>(m) / static_cast<double>(n_mels + 1));
  }
  torch::Tensor filters = torch::zeros({bins, n_mels});
  auto f_at = filters.accessor<float, 2>();
  for (std::int64_t m = 0; m < n_mels; ++m) {
    float sum = 0.0f;
    for (std::int64_t k = 0; k < bins; ++k) {
      const double f =
          static_cast<double>(k) * static_cast<double>(rate) / static_cast<double>(n_fft);
      const double up = (f - edges[m]) / (edges[m + 1] - edges[m]);
      const double down = (edges[m + 2] - f) / (edges[m + 2] - edges[m + 1]);
      f_at[k][m] = static_cast<float>(std::max(0.0, std::min(up, down)));
      sum += f_at[k][m];
    }
    if (sum == 0.0f) {
      const auto k =
          std::lround(edges[m + 1] * static_cast<double>(n_fft) / static_cast<double>(rate));
      f_at[std::clamp<long>(k, 0, bins - 1)][m] = 1.0f;
    }
  }
  return filters;
}

}  // namespace

void AudioEncoderConfig::validate() const {
  require_positive("sample_rate", sample_rate);
  if (n_fft < 16) {
    throw_bad_config("audio_encoder.n_fft must be >= 16, got " + std::to_string(n_fft));
  }
  require_positive("hop", hop);
  if (n_mels < 1 || n_mels > n_fft / 2) {
    throw_bad_config("audio_encoder.n_mels must be in 1.." + std::to_string(n_fft / 2) +
                     " for n_fft " + std::to_string(n_fft) + ", got " + std::to_string(n_mels));
  }
  if (widths.empty()) throw_bad_config("audio_encoder.widths must not be empty");
  for (auto w : widths) require_positive("widths (every entry)", w);
  require_positive("blocks_per_stage", blocks_per_stage);
  require_positive("expansion", expansion);
  require_positive("embed_dim", embed_dim);
  require_positive("groups", groups);
  // GroupNorm also sees each block's expanded width, in · expansion, which any divisor of
  // every width divides too.
  for (auto w : widths) require_divides("every width", groups, w);
}

LogMelImpl::LogMelImpl(const AudioEncoderConfig& config) : n_fft_(config.n_fft), hop_(config.hop) {
  config.validate();
  // Periodic Hann, as vla::audio::dsp::hann_window: 0.5 - 0.5 cos(2π i / n).
  window_ = register_buffer("window", torch::hann_window(n_fft_, /*periodic=*/true));
  filters_ = register_buffer("filters", mel_filterbank(config.n_mels, n_fft_, config.sample_rate));
}

torch::Tensor LogMelImpl::forward(const torch::Tensor& waves) {
  if (waves.dim() != 2 || waves.size(1) < 1) {
    throw_invalid_argument("LogMel expects waves [B, N] with N >= 1, got " +
                           c10::str(waves.sizes()));
  }
  // Centred frames as audio::log_mel: frame f covers [f·hop − n_fft/2, f·hop − n_fft/2 + n_fft)
  // with zeros outside the clip. Padding n_fft/2 before and the rest after gives 1 + N / hop
  // frames for odd n_fft too (torch::stft's centring would not).
  const std::int64_t left = n_fft_ / 2;
  torch::Tensor padded =
      torch::constant_pad_nd(waves.to(torch::kFloat), {left, n_fft_ - left}, 0.0);
  torch::Tensor frames = padded.unfold(1, n_fft_, hop_) * window_;            // [B, T, n_fft]
  torch::Tensor power = torch::fft::rfft(frames, n_fft_, -1).abs().square();  // [B, T, bins]
  torch::Tensor mel = torch::matmul(power, filters_);                         // [B, T, n_mels]
  return mel.clamp_min(1e-10).log().unsqueeze(1);
}

AudioEncoderImpl::AudioEncoderImpl(const AudioEncoderConfig& config) : config_(config) {
  config_.validate();
  log_mel_ = register_module("log_mel", LogMel(config_));
  const std::int64_t stem_width = config_.widths.front();
  stem_ = register_module(
      "stem", torch::nn::Conv2d(
                  torch::nn::Conv2dOptions(1, stem_width, 3).stride(2).padding(1).bias(false)));
  stem_norm_ = register_module("stem_norm", torch::nn::GroupNorm(config_.groups, stem_width));
  stages_ = register_module("stages", torch::nn::Sequential());
  // The first block after the stem does not expand (expansion 1, as MobileNetV2's first
  // bottleneck): expanding at the stem's resolution would cost a quarter of the network's FLOPs.
  std::int64_t in = stem_width;
  for (auto w : config_.widths) {
    for (std::int64_t b = 0; b < config_.blocks_per_stage; ++b) {
      const std::int64_t expansion = stages_->size() == 0 ? 1 : config_.expansion;
      stages_->push_back(InvertedResidual(in, w, b == 0 ? 2 : 1, expansion, config_.groups));
      in = w;
    }
  }
  embed_ = register_module("embed", Linear(config_.widths.back(), config_.embed_dim));
}

AudioEmbedding AudioEncoderImpl::forward(const torch::Tensor& waves) {
  // Speech-level log-mel lies around -5..5 (silence reaches ln 1e-10 ≈ -23).
  torch::Tensor x = (log_mel_->forward(waves) + 4.5) / 5.0;  // [B, 1, T, n_mels]
  x = torch::silu(stem_norm_->forward(stem_->forward(x)));
  x = stages_->forward(x);                           // [B, C, T', F']
  torch::Tensor pooled = x.mean(3).transpose(1, 2);  // [B, T', C]
  AudioEmbedding out;
  out.frames = embed_->forward(pooled);
  out.clip = out.frames.mean(1);
  return out;
}

AudioClassifierImpl::AudioClassifierImpl(const AudioEncoderConfig& config,
                                         std::int64_t num_classes) {
  if (num_classes < 1) {
    throw_bad_config("audio classifier: num_classes must be positive, got " +
                     std::to_string(num_classes));
  }
  encoder = register_module("encoder", AudioEncoder(config));
  head = register_module("head", Linear(config.embed_dim, num_classes));
}

torch::Tensor AudioClassifierImpl::forward(const torch::Tensor& waves) {
  return head->forward(encoder->forward(waves).clip);
}

}  // namespace vla::nn
