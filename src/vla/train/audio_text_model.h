// The stage-1 model of seed 003 (§3.2.1): a frozen audio encoder, the trainable audio prefix
// (projector and optional <audio> tokens, nn/audio_prefix.h) and a language model with LoRA on
// q/v. It gives the two things the dual loss needs:
//   embeddings  — audio: the LM's hidden states over the audio tokens, averaged; text: the LM's
//                 hidden states over a caption, averaged (both in the LM's own space, so the
//                 contrastive loss also shapes what the LM does with audio tokens);
//   generation  — the caption's tokens predicted after [audio tokens] + the text anchor
//                 ("The sound of"), teacher forced.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <string>
#include <vector>

#include "vla/nn/audio_encoder.h"
#include "vla/nn/audio_prefix.h"
#include "vla/nn/llama.h"
#include "vla/text/tokenizer.h"

namespace vla::train {

// f over consecutive row slices of `input` (at most `batch` rows each), concatenated: bounded
// memory when encoding a whole clip pool or split.
torch::Tensor in_batches(const torch::Tensor& input, std::int64_t batch,
                         const std::function<torch::Tensor(const torch::Tensor&)>& f);

// Ids [B, T] int64, padded with -1.
torch::Tensor pad_token_rows(const std::vector<std::vector<text::TokenId>>& rows);

class AudioTextModelImpl : public torch::nn::Module {
 public:
  AudioTextModelImpl(nn::AudioEncoder encoder, const nn::AudioPrefixConfig& prefix,
                     const nn::LlamaConfig& lm);

  // Frozen encoder frames for waves [B, N] (no gradient).
  torch::Tensor encode_frames(const torch::Tensor& waves);
  torch::Tensor audio_embedding(const torch::Tensor& frames);  // -> [B, C]
  torch::Tensor text_embedding(const torch::Tensor& ids);      // ids [B, T] -> [B, C]
  // Cross-entropy of `targets` [B, T] (-1 padded) after [audio tokens] + anchor [A].
  torch::Tensor caption_loss(const torch::Tensor& frames, const std::vector<text::TokenId>& anchor,
                             const torch::Tensor& targets);
  // Greedy continuation of [audio tokens of one clip] + anchor until `stop` or max_tokens.
  std::vector<text::TokenId> generate(const torch::Tensor& frames,
                                      const std::vector<text::TokenId>& anchor, text::TokenId stop,
                                      std::int64_t max_tokens);
  // Causal-LM loss on text rows [B, T] (-1 padded): the text-only pretraining of the LM.
  torch::Tensor text_lm_loss(const torch::Tensor& ids);

  nn::AudioEncoder encoder{nullptr};
  nn::AudioPrefix prefix{nullptr};
  nn::LlamaForCausalLM lm{nullptr};
  torch::Tensor logit_scale;  // log(1 / temperature), learned (CLIP)

 private:
  // Hidden states of [prefix embeds (one block)] + text ids (causal), with the key mask.
  torch::Tensor run(const torch::Tensor& prefix_embeds, const torch::Tensor& ids);
};
TORCH_MODULE(AudioTextModel);

}  // namespace vla::train
