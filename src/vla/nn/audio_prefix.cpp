#include "vla/nn/audio_prefix.h"

#include <string>

#include "vla/core/error.h"

namespace vla::nn {

void AudioPrefixConfig::validate() const {
  if (num_tokens < 1 || num_tokens > 256) {
    throw Error(ErrorCategory::kBadConfig,
                "audio_prefix.num_tokens must be in 1..256, got " + std::to_string(num_tokens));
  }
  if (projector_hidden < 0) {
    throw Error(ErrorCategory::kBadConfig, "audio_prefix.projector_hidden must be >= 0, got " +
                                               std::to_string(projector_hidden));
  }
}

AudioPrefixImpl::AudioPrefixImpl(const AudioPrefixConfig& config, std::int64_t encoder_dim,
                                 std::int64_t lm_dim)
    : config_(config) {
  config_.validate();
  projector = register_module("projector", Projector(encoder_dim, lm_dim, config.projector_hidden));
  if (config_.special_tokens) {
    audio_begin = register_parameter("audio_begin", torch::randn({lm_dim}) * 0.02);
    audio_end = register_parameter("audio_end", torch::randn({lm_dim}) * 0.02);
  }
}

torch::Tensor AudioPrefixImpl::forward(const torch::Tensor& frames) {
  TORCH_CHECK(frames.dim() == 3, "AudioPrefix: frames must be [B, T, E]");
  // Pool in time: [B, E, T] -> [B, E, K] -> [B, K, E]. Adaptive pooling keeps every frame's
  // contribution whatever the clip length, so a policy's 1 s buffer and a corpus clip agree.
  torch::Tensor pooled =
      torch::adaptive_avg_pool1d(frames.transpose(1, 2), config_.num_tokens).transpose(1, 2);
  torch::Tensor tokens = projector->forward(pooled);
  if (!config_.special_tokens) return tokens;
  const auto b = tokens.size(0);
  torch::Tensor begin = audio_begin.view({1, 1, -1}).expand({b, 1, tokens.size(2)});
  torch::Tensor end = audio_end.view({1, 1, -1}).expand({b, 1, tokens.size(2)});
  return torch::cat({begin, tokens, end}, 1);
}

void AudioPrefixImpl::init_special_tokens(const torch::Tensor& value) {
  if (!config_.special_tokens) return;
  torch::NoGradGuard no_grad;
  audio_begin.copy_(value.reshape_as(audio_begin));
  audio_end.copy_(value.reshape_as(audio_end));
}

}  // namespace vla::nn
