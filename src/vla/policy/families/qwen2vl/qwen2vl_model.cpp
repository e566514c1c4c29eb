#include "vla/policy/families/qwen2vl/qwen2vl_model.h"

#include <optional>

#include "vla/core/error.h"
#include "vla/policy/families/qwen2vl/qwen2vl_rope_index.h"
#include "vla/policy/families/qwen2vl/qwen2vl_weights.h"

namespace vla::policy::qwen2vl {

Qwen2VLForConditionalGenerationImpl::Qwen2VLForConditionalGenerationImpl(const Config& config,
                                                                         Construction construction)
    : config_(config) {
  config_.validate();
  std::optional<MetaConstructionScope> meta;
  if (construction == Construction::kSkeleton) meta.emplace();
  build();
}

void Qwen2VLForConditionalGenerationImpl::build() {
  visual = register_module("visual", VisionTransformer(config_.vision_config));
  model = register_module("model", TextModel(config_));
  if (!config_.tie_word_embeddings) {
    lm_head =
        register_module("lm_head", nn::Linear(config_.hidden_size, config_.vocab_size, false));
  }
}

torch::Tensor Qwen2VLForConditionalGenerationImpl::logits(const torch::Tensor& hidden) {
  if (lm_head) return project(*lm_head, hidden);
  return tied_logits(*model->embed_tokens, model->embed_tokens->weight, hidden);
}

torch::Tensor Qwen2VLForConditionalGenerationImpl::input_embeddings(const torch::Tensor& ids,
                                                                    const ImageBatch* images) {
  torch::Tensor embeds = model->embed(ids);
  torch::Tensor slots = (ids == config_.image_token_id).reshape({-1}).nonzero().reshape({-1});
  const std::int64_t wanted = slots.size(0);
  if (images == nullptr || images->grids.empty()) {
    if (wanted != 0)
      throw_invalid_argument("qwen2_vl: the prompt holds " + std::to_string(wanted) +
                             " image tokens but no image was given");
    return embeds;
  }
  torch::Tensor features = visual->forward(images->pixel_values, images->grids);
  if (features.size(0) != wanted)
    throw_invalid_argument("qwen2_vl: the images give " + std::to_string(features.size(0)) +
                           " merged tokens but the prompt holds " + std::to_string(wanted) +
                           " image tokens");
  const auto shape = embeds.sizes().vec();
  return embeds.reshape({-1, shape.back()}).index_copy(0, slots, features).view(shape);
}

namespace {

// [1, T, S + T]: query i sees every cached key and the new keys up to itself.
torch::Tensor qwen2vl_causal_mask(std::int64_t past, std::int64_t t) {
  torch::Tensor q = torch::arange(t, torch::kLong).unsqueeze(1) + past;
  torch::Tensor k = torch::arange(past + t, torch::kLong).unsqueeze(0);
  return (k <= q).unsqueeze(0);
}

}  // namespace

torch::Tensor Qwen2VLForConditionalGenerationImpl::forward(const torch::Tensor& input_ids,
                                                           const ImageBatch* images,
                                                           DecodeState* state, bool last_only) {
  if (input_ids.dim() != 2) throw_invalid_argument("qwen2_vl: input_ids must be [B, T]");
  const std::int64_t t = input_ids.size(1);
  const std::int64_t past = state != nullptr ? state->cache.length() : 0;
  torch::Tensor embeds = input_embeddings(input_ids, images);
  torch::Tensor positions;
  if (past == 0) {
    RopeIndex index =
        rope_index(input_ids, images != nullptr ? images->grids : std::vector<GridThw>{}, config_);
    positions = index.positions;
    if (state != nullptr) state->rope_deltas = index.deltas;
  } else {
    positions = continued_positions(past, t, state->rope_deltas);
  }
  torch::Tensor mask = qwen2vl_causal_mask(past, t);
  nn::KVCache* cache = state != nullptr ? &state->cache : nullptr;
  torch::Tensor hidden = model->forward(embeds, positions, mask, cache, cache);
  return logits(last_only ? hidden.narrow(1, t - 1, 1) : hidden);
}

}  // namespace vla::policy::qwen2vl
