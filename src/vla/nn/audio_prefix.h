// Audio as soft-prompt tokens in a language model's input space (seed 003 §3.1.1): the frozen
// encoder's frame embeddings are pooled in time to a few tokens and mapped by the projector
// (Linear -> GELU -> Linear) to the LM width, optionally wrapped in learned <audio> / </audio>
// embeddings (the seed compares both). The policy's prefix and the stage-1 alignment model
// share this module, so aligned weights move into the policy by name.
//
// Names: projector.linear_{1,2}.{weight,bias}, audio_begin, audio_end (special_tokens only).
#pragma once

#include <torch/torch.h>

#include <cstdint>

#include "vla/nn/audio_encoder.h"
#include "vla/nn/projector.h"

namespace vla::nn {

struct AudioPrefixConfig {
  std::int64_t num_tokens = 4;        // encoder frames are average-pooled in time to this many
  std::int64_t projector_hidden = 0;  // 0 = the LM width
  bool special_tokens = true;         // learned begin/end embeddings around the audio tokens
  template <class V>
  void visit(V& v) {
    v("num_tokens", num_tokens);
    v("projector_hidden", projector_hidden);
    v("special_tokens", special_tokens);
  }
  void validate() const;  // throws kBadConfig naming the field
  // Tokens per clip in the LM sequence: num_tokens, plus two with special_tokens.
  std::int64_t sequence_length() const { return num_tokens + (special_tokens ? 2 : 0); }
};

class AudioPrefixImpl : public torch::nn::Module {
 public:
  AudioPrefixImpl(const AudioPrefixConfig& config, std::int64_t encoder_dim, std::int64_t lm_dim);
  // frames [B, T', encoder_dim] -> [B, sequence_length(), lm_dim]
  torch::Tensor forward(const torch::Tensor& frames);
  // Sets the begin/end embeddings to `value` [lm_dim] (the seed starts them at the embedding of
  // the word "audio", so they mean something before any training). No-op without them.
  void init_special_tokens(const torch::Tensor& value);
  const AudioPrefixConfig& config() const { return config_; }

  Projector projector{nullptr};
  torch::Tensor audio_begin, audio_end;  // [lm_dim]; undefined without special_tokens

 private:
  AudioPrefixConfig config_;
};
TORCH_MODULE(AudioPrefix);

}  // namespace vla::nn
