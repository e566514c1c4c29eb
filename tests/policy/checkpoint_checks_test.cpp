// What Policy::load refuses besides mis-named or mis-shaped tensors: NaN/Inf weights (named),
// a normalization.json that is missing or disagrees with model.safetensors, and config.json
// sizes beyond their limits; and what Policy::act refuses to return: a non-finite action.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "test_util.h"
#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/safetensors_torch.h"
#include "vla/policy/policy.h"

namespace vla::policy {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A saved tiny flow policy with 3-D state (so both normalizers are in the checkpoint), fitted to
// non-trivial statistics so a zeroed normalization.json differs from them.
fs::path saved_policy(const std::string& name) {
  PolicyConfig c = testing::tiny_policy_config("flow");
  c.state_dim = 3;
  auto p = Policy::create(c, testing::cached_command_tokenizer_json(), 1);
  torch::manual_seed(2);
  p->fit_normalizers(torch::randn({20, c.chunk_size, c.action_dim}) * 0.5 + 0.3,
                     torch::randn({20, 3}) * 2.0);
  p->model()->eval();
  const fs::path dir = vla::testing::fresh_path(name);
  p->save(dir);
  return dir;
}

std::string load_error(const fs::path& dir) {
  try {
    Policy::load(dir);
  } catch (const vla::Error& e) {
    return e.what();
  }
  return "<loaded>";
}

Observation observation() {
  Observation obs;
  Image img(16, 16, 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = (i * 13) & 255;
  obs.images["front"] = img;
  obs.instruction = "go to the red ball";
  obs.state = {0.1, -0.2, 0.3};
  return obs;
}

TEST(CheckpointChecks, ACleanCheckpointLoadsAndActsFinite) {
  const fs::path dir = saved_policy("ckpt_clean");
  auto p = Policy::load(dir);
  auto state = p->new_episode(0);
  EXPECT_TRUE(torch::isfinite(p->act(observation(), state).chunk.actions).all().item<bool>());
}

TEST(CheckpointChecks, LoadRefusesNanAndInfWeightsNamingEachTensor) {
  const fs::path dir = saved_policy("ckpt_nan");
  auto tensors = safetensors::load(dir / "model.safetensors");
  const std::string nan_name = "backbone.model.layers.0.self_attn.q_proj.weight";
  const std::string inf_name = "action_normalizer.std";
  ASSERT_TRUE(tensors.count(nan_name) && tensors.count(inf_name));
  safetensors::NamedTensors broken;
  for (auto& [name, t] : tensors) {
    torch::Tensor c = t.clone();
    if (name == nan_name) c.view(-1)[3] = std::numeric_limits<float>::quiet_NaN();
    if (name == inf_name) c[0] = std::numeric_limits<float>::infinity();
    broken.emplace_back(name, c);
  }
  safetensors::save(dir / "model.safetensors", broken);
  const std::string e = load_error(dir);
  EXPECT_NE(e.find("non-finite weights"), std::string::npos) << e;
  EXPECT_NE(e.find("tensor '" + nan_name + "': 1 of "), std::string::npos) << e;
  EXPECT_NE(e.find("tensor '" + inf_name + "': 1 of 2 values are NaN or Inf"), std::string::npos)
      << e;
}

TEST(CheckpointChecks, LoadRefusesAZeroedNormalizationJsonNamingTheField) {
  const fs::path dir = saved_policy("ckpt_norm_zeroed");
  json norm = json::parse(read_file(dir / "normalization.json"));
  for (auto& v : norm["action"]["std"]) v = 0.0;
  write_file_atomic(dir / "normalization.json", norm.dump(2));
  const std::string e = load_error(dir);
  EXPECT_NE(e.find("normalization.json: action.std[0] is 0, model.safetensors holds"),
            std::string::npos)
      << e;
}

TEST(CheckpointChecks, LoadRefusesAMissingOrIncompleteNormalizationJson) {
  const fs::path dir = saved_policy("ckpt_norm_missing");
  json norm = json::parse(read_file(dir / "normalization.json"));
  norm.erase("state");
  write_file_atomic(dir / "normalization.json", norm.dump(2));
  EXPECT_NE(load_error(dir).find("normalization.json: 'state' is missing"), std::string::npos)
      << load_error(dir);
  fs::remove(dir / "normalization.json");
  EXPECT_NE(load_error(dir).find("normalization.json is missing"), std::string::npos)
      << load_error(dir);
}

TEST(CheckpointChecks, LoadRefusesANormalizationModeOtherThanTheModels) {
  const fs::path dir = saved_policy("ckpt_norm_mode");
  json norm = json::parse(read_file(dir / "normalization.json"));
  norm["action"]["mode"] = "min_max";
  write_file_atomic(dir / "normalization.json", norm.dump(2));
  const std::string e = load_error(dir);
  EXPECT_NE(e.find("action.mode is \"min_max\", the model normalizes with \"mean_std\""),
            std::string::npos)
      << e;
}

TEST(CheckpointChecks, HugeChunkSizeInConfigJsonIsAOneLineConfigError) {
  const fs::path dir = saved_policy("ckpt_huge_chunk");
  json config = json::parse(read_file(dir / "config.json"));
  config["chunk_size"] = std::int64_t{1} << 40;
  write_file_atomic(dir / "config.json", config.dump(2));
  try {
    Policy::load(dir);
    FAIL() << "a 2^40 chunk loaded";
  } catch (const vla::Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadConfig);
    const std::string m = e.what();
    EXPECT_NE(m.find("config.json: policy.chunk_size is 1099511627776, above its limit of 1024"),
              std::string::npos)
        << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

// Every size-like key has an upper limit, named with its key in the error.
TEST(CheckpointChecks, EverySizeKeyHasALimit) {
  const std::int64_t huge = std::int64_t{1} << 40;
  const std::vector<std::pair<std::string, std::function<void(PolicyConfig&)>>> cases = {
      {"policy.image_size", [&](PolicyConfig& c) { c.image_size = huge; }},
      {"policy.state_dim", [&](PolicyConfig& c) { c.state_dim = huge; }},
      {"policy.max_instruction_tokens", [&](PolicyConfig& c) { c.max_instruction_tokens = huge; }},
      {"policy.chunk_size", [&](PolicyConfig& c) { c.chunk_size = huge; }},
      {"policy.action_dim", [&](PolicyConfig& c) { c.action_dim = huge; }},
      {"policy.chunk_size × action_dim",
       [&](PolicyConfig& c) {
         c.chunk_size = 1024;
         c.action_dim = 256;
       }},
      {"policy.vit.hidden_size", [&](PolicyConfig& c) { c.vit.hidden_size = huge; }},
      {"policy.vit.num_layers", [&](PolicyConfig& c) { c.vit.num_layers = huge; }},
      {"policy.vit.intermediate_size", [&](PolicyConfig& c) { c.vit.intermediate_size = huge; }},
      {"policy.vit patches",
       [&](PolicyConfig& c) {
         c.image_size = 1024;
         c.vit.patch_size = 8;
       }},
      {"policy.resnet.widths[]",
       [&](PolicyConfig& c) {
         c.resnet.widths = {32, huge};
       }},
      {"policy.resnet.blocks_per_stage",
       [&](PolicyConfig& c) { c.resnet.blocks_per_stage = huge; }},
      {"policy.backbone.vocab_size", [&](PolicyConfig& c) { c.backbone.vocab_size = huge; }},
      {"policy.backbone.hidden_size", [&](PolicyConfig& c) { c.backbone.hidden_size = huge; }},
      {"policy.backbone.intermediate_size",
       [&](PolicyConfig& c) { c.backbone.intermediate_size = huge; }},
      {"policy.backbone.num_hidden_layers", [&](PolicyConfig& c) { c.backbone.num_layers = huge; }},
      {"policy.backbone.num_attention_heads",
       [&](PolicyConfig& c) { c.backbone.num_heads = huge; }},
      {"policy.backbone.head_dim", [&](PolicyConfig& c) { c.backbone.head_dim = huge; }},
      {"policy.expert.hidden_size", [&](PolicyConfig& c) { c.expert.hidden_size = huge; }},
      {"policy.expert.num_layers", [&](PolicyConfig& c) { c.expert.num_layers = huge; }},
      {"policy.lora.rank", [&](PolicyConfig& c) { c.lora.rank = huge; }},
      {"policy.flow.steps must be in [1, 10000]", [&](PolicyConfig& c) { c.flow.steps = huge; }},
      {"policy.diffusion.train_steps must be in [2, 100000]",
       [&](PolicyConfig& c) { c.diffusion.train_steps = huge; }},
      {"policy.token.bins must be in [2, 65536]", [&](PolicyConfig& c) { c.token.bins = huge; }},
      {"policy.json.samples must be in [1, 1024]", [&](PolicyConfig& c) { c.json.samples = huge; }},
  };
  for (const auto& [key, set] : cases) {
    PolicyConfig c = testing::tiny_policy_config("flow");
    set(c);
    try {
      c.validate();
      ADD_FAILURE() << key << ": validated";
    } catch (const vla::Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::kBadConfig) << key;
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << key << ": " << e.what();
    }
  }
  // The presets stay within every limit.
  for (const char* head : {"flow", "diffusion", "token", "json"}) {
    EXPECT_NO_THROW(PolicyConfig::preset(head).validate()) << head;
  }
}

// A policy built in memory is not checked by load(): act() itself throws instead of handing a
// robot, a server or an evaluation a NaN.
TEST(CheckpointChecks, ActRefusesANonFiniteActionChunk) {
  PolicyConfig c = testing::tiny_policy_config("flow");
  auto p = Policy::create(c, testing::cached_command_tokenizer_json(), 1);
  p->model()->eval();
  {
    torch::NoGradGuard g;
    p->model()->action_normalizer->mean[1] = std::numeric_limits<float>::quiet_NaN();
  }
  auto state = p->new_episode(0);
  try {
    p->act(observation(), state);
    FAIL() << "a non-finite chunk was returned";
  } catch (const vla::Error& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite value (step 0, dim 1 is NaN)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace vla::policy
