// The Qwen2-VL forward at toy size on a synthetic bf16 checkpoint: image + text gives finite
// logits of the right shape, later tokens never change earlier logits, KV-cache decoding equals
// the full forward (a last-position-only prefill gives its final row and the same cache), and LoRA
// attaches to q_proj / v_proj by name and trains over a bf16 base.
#include "vla/policy/families/qwen2vl/qwen2vl_model.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/nn/lora.h"
#include "vla/policy/families/qwen2vl/qwen2vl_checkpoint.h"
#include "vla/policy/families/qwen2vl/qwen2vl_image.h"

namespace vla::policy::qwen2vl {
namespace {

namespace fs = std::filesystem;

// A loaded tiny checkpoint, a 16 x 24 image (grid 4 x 6 patches -> 6 merged tokens) and a
// prompt around it.
struct TinySetup {
  Config config = qwen2vl_tiny();
  Qwen2VLForConditionalGeneration model{nullptr};
  ImageBatch images;
  torch::Tensor ids;  // [1, T]

  explicit TinySetup(const std::string& name) {
    const fs::path dir = vla::testing::fresh_dir(name);
    SyntheticCheckpointOptions o;
    o.seed = 3;
    o.max_shard_bytes = 20'000;
    o.weight_std = 0.2;  // large enough that every path visibly moves the logits
    write_synthetic_checkpoint(dir, config, o);
    model = load_model(dir);
    model->eval();
    torch::manual_seed(0);
    torch::Tensor image = torch::randint(0, 256, {16, 24, 3}, torch::kLong).to(torch::kByte);
    ImageProcessorOptions p;
    p.min_pixels = 8 * 8;
    p.max_pixels = 64 * 64;
    ImagePatches patches = preprocess_image(image, config.vision_config, p);
    images.pixel_values = patches.pixel_values;
    images.grids = {patches.grid};
    std::vector<std::int64_t> tokens = {5, 17, config.vision_start_token_id};
    for (int i = 0; i < 6; ++i) tokens.push_back(config.image_token_id);
    for (std::int64_t t :
         {config.vision_end_token_id, std::int64_t{40}, std::int64_t{41}, std::int64_t{42}})
      tokens.push_back(t);
    ids = torch::tensor(tokens, torch::kLong).unsqueeze(0);
  }
};

TEST(Qwen2VLModel, ImageAndTextGiveFiniteLogitsOfTheRightShape) {
  TinySetup s("qwen2vl_forward");
  torch::NoGradGuard no_grad;
  EXPECT_EQ(s.images.grids.front(), (GridThw{1, 4, 6}));
  torch::Tensor logits = s.model->forward(s.ids, &s.images);
  EXPECT_EQ(logits.sizes(), (std::vector<std::int64_t>{1, s.ids.size(1), s.config.vocab_size}));
  EXPECT_EQ(logits.scalar_type(), torch::kFloat);
  EXPECT_TRUE(torch::isfinite(logits).all().item<bool>());
  // The image matters: another image changes the logits after it.
  ImageBatch other = s.images;
  other.pixel_values = -s.images.pixel_values;
  torch::Tensor changed = s.model->forward(s.ids, &other);
  EXPECT_GT((changed - logits).abs().max().item<float>(), 1e-4);
}

TEST(Qwen2VLModel, FutureTokensDoNotChangeEarlierLogits) {
  TinySetup s("qwen2vl_causal");
  torch::NoGradGuard no_grad;
  torch::Tensor a = s.model->forward(s.ids, &s.images);
  torch::Tensor ids = s.ids.clone();
  const std::int64_t t = ids.size(1);
  ids[0][t - 1] = 99;
  torch::Tensor b = s.model->forward(ids, &s.images);
  EXPECT_TRUE(torch::allclose(a.narrow(1, 0, t - 1), b.narrow(1, 0, t - 1), 1e-5, 1e-6));
  EXPECT_GT((a.select(1, t - 1) - b.select(1, t - 1)).abs().max().item<float>(), 1e-4);
}

TEST(Qwen2VLModel, KvCacheDecodeEqualsFullForward) {
  TinySetup s("qwen2vl_kv_cache");
  torch::NoGradGuard no_grad;
  const std::int64_t t = s.ids.size(1), prompt = t - 3;
  torch::Tensor full = s.model->forward(s.ids, &s.images);
  DecodeState state;
  torch::Tensor first = s.model->forward(s.ids.narrow(1, 0, prompt), &s.images, &state);
  EXPECT_EQ(state.cache.length(), prompt);
  EXPECT_TRUE(torch::allclose(first, full.narrow(1, 0, prompt), 1e-5, 1e-5));
  for (std::int64_t i = prompt; i < t; ++i) {
    torch::Tensor step = s.model->forward(s.ids.narrow(1, i, 1), nullptr, &state);
    EXPECT_TRUE(torch::allclose(step.squeeze(1), full.select(1, i), 1e-5, 1e-5)) << "token " << i;
  }
  EXPECT_EQ(state.cache.length(), t);
}

TEST(Qwen2VLModel, LastOnlyPrefillGivesTheFinalPositionsLogitsAndTheSameCache) {
  TinySetup s("qwen2vl_last_only");
  torch::NoGradGuard no_grad;
  const std::int64_t t = s.ids.size(1);
  DecodeState full_state, last_state;
  torch::Tensor full = s.model->forward(s.ids, &s.images, &full_state);
  torch::Tensor last = s.model->forward(s.ids, &s.images, &last_state, /*last_only=*/true);
  EXPECT_EQ(last.sizes(), (std::vector<std::int64_t>{1, 1, s.config.vocab_size}));
  EXPECT_TRUE(torch::allclose(last.select(1, 0), full.select(1, t - 1), 1e-5, 1e-5));
  EXPECT_EQ(last_state.cache.length(), t);
  // Decoding goes on from either prefill identically.
  const torch::Tensor next = torch::tensor({{std::int64_t{7}}}, torch::kLong);
  EXPECT_TRUE(torch::allclose(s.model->forward(next, nullptr, &last_state),
                              s.model->forward(next, nullptr, &full_state), 1e-5, 1e-5));
}

TEST(Qwen2VLModel, LoraAttachesToQAndVProjByNameAndTrainsOverBf16) {
  TinySetup s("qwen2vl_lora");
  nn::LoraConfig lora;  // seed 001's defaults: rank 16, alpha 32, q_proj + v_proj
  const auto adapted = nn::apply_lora(*s.model, lora, 1);
  ASSERT_EQ(adapted.size(), 2u * static_cast<std::size_t>(s.config.num_hidden_layers));
  for (const auto& path : adapted) {
    EXPECT_TRUE(path.ends_with("self_attn.q_proj") || path.ends_with("self_attn.v_proj")) << path;
    EXPECT_EQ(path.rfind("model.layers.", 0), 0u) << path;
  }
  for (const auto& p : s.model->named_parameters()) {
    const bool adapter = p.key().find("lora_") != std::string::npos;
    EXPECT_EQ(p.value().requires_grad(), adapter) << p.key();
    if (adapter) {
      EXPECT_EQ(p.value().scalar_type(), torch::kFloat) << p.key();
    }
  }
  s.model->train();
  torch::Tensor logits = s.model->forward(s.ids, &s.images);
  torch::Tensor target = s.ids.narrow(1, 1, s.ids.size(1) - 1).reshape({-1});
  torch::Tensor loss = torch::nn::functional::cross_entropy(
      logits.narrow(1, 0, s.ids.size(1) - 1).reshape({-1, s.config.vocab_size}), target);
  loss.backward();
  auto params = s.model->named_parameters();
  const torch::Tensor& grad = params["model.layers.0.self_attn.q_proj.lora_B"].grad();
  ASSERT_TRUE(grad.defined());
  EXPECT_GT(grad.abs().sum().item<float>(), 0.0f);
}

TEST(Qwen2VLModel, TextOnlyPromptRunsWithoutImages) {
  TinySetup s("qwen2vl_text_only");
  torch::NoGradGuard no_grad;
  torch::Tensor ids = torch::tensor({1, 2, 3, 4}, torch::kLong).unsqueeze(0);
  torch::Tensor logits = s.model->forward(ids);
  EXPECT_EQ(logits.size(1), 4);
  EXPECT_TRUE(torch::isfinite(logits).all().item<bool>());
  EXPECT_THROW(s.model->forward(s.ids), Error);  // image tokens but no image
}

}  // namespace
}  // namespace vla::policy::qwen2vl
