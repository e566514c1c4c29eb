// Qwen2VLForConditionalGeneration: the vision tower, the M-RoPE language model and the LM head,
// registered as "visual", "model" and "lm_head" so named_parameters() are the published
// checkpoint names exactly (qwen2vl_layout.h; the schema test compares them).
//
// Construction::kSkeleton builds the whole tree on meta tensors (qwen2vl_weights.h): no memory
// at any size, ready for load_model() to bind every parameter to a checkpoint's mapping.
// Construction::kRandom allocates fp32 weights with the nn modules' default initialisation.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "vla/nn/attention.h"
#include "vla/nn/linear.h"
#include "vla/policy/families/qwen2vl/qwen2vl_config.h"
#include "vla/policy/families/qwen2vl/qwen2vl_text.h"
#include "vla/policy/families/qwen2vl/qwen2vl_vision.h"

namespace vla::policy::qwen2vl {

enum class Construction { kRandom, kSkeleton };

// Images of one call, concatenated in prompt order (qwen2vl_image.h makes each).
struct ImageBatch {
  torch::Tensor pixel_values;  // [sum of t*h*w, C*T*P*P]
  std::vector<GridThw> grids;
};

// A sequence being decoded: its keys/values and its M-RoPE offset (from the prompt's images).
struct DecodeState {
  nn::KVCache cache;
  torch::Tensor rope_deltas;  // [B] int64, set by the first (prefill) call
};

class Qwen2VLForConditionalGenerationImpl : public torch::nn::Module {
 public:
  explicit Qwen2VLForConditionalGenerationImpl(const Config& config,
                                               Construction construction = Construction::kRandom);

  // input_ids [B, T] -> logits [B, T, vocab] fp32. `images` (may be null) replace the
  // <|image_pad|> tokens' embeddings, in order. Without `state` this is one causal pass over
  // the prompt. With `state`, the first call is the prefill and stores the cache and deltas; later
  // calls take the next tokens only and extend the cache (no images then). `last_only`: the
  // logits of the final position alone, [B, 1, vocab] — what generation reads; over a prompt of
  // T tokens it saves (T − 1) of the LM head's rows, 2·hidden·vocab FLOP each (about 0.47 GFLOP
  // at the 2B size: 49 of a 106-token prefill's 329 GFLOP, measured ~1 % of its int8 time).
  torch::Tensor forward(const torch::Tensor& input_ids, const ImageBatch* images = nullptr,
                        DecodeState* state = nullptr, bool last_only = false);

  // Text embeddings with the merged image features scattered into the image-token slots.
  torch::Tensor input_embeddings(const torch::Tensor& input_ids, const ImageBatch* images);
  torch::Tensor logits(const torch::Tensor& hidden);  // [..., C] -> [..., vocab]

  const Config& config() const { return config_; }

  VisionTransformer visual{nullptr};
  TextModel model{nullptr};
  nn::Linear lm_head{nullptr};  // null when tie_word_embeddings

 private:
  void build();
  Config config_;
};
TORCH_MODULE(Qwen2VLForConditionalGeneration);

}  // namespace vla::policy::qwen2vl
