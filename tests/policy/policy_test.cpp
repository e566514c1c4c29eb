// Policy: every head overfits a tiny image + text dataset through act(); checkpoints round-trip
// bit-exactly and strict loading names the tensor that does not fit.
#include "vla/policy/policy.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>

#include "test_util.h"
#include "tests/support/temp_dir.h"
#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/safetensors_torch.h"

namespace vla::policy {
namespace {

namespace fs = std::filesystem;

PolicyConfig tiny_config(const std::string& head) {
  PolicyConfig c;
  c.head = head;
  c.image_size = 16;
  c.vit.patch_size = 8;
  c.vit.hidden_size = 32;
  c.vit.num_layers = 1;
  c.vit.num_heads = 2;
  c.vit.intermediate_size = 64;
  c.backbone = testing::tiny_backbone(300);
  c.state_dim = 3;
  c.expert.hidden_size = 32;
  c.expert.intermediate_size = 64;
  c.chunk_size = 4;
  c.action_dim = 2;
  c.token.temperature = 0.0;  // greedy
  c.diffusion.sample_steps = 50;
  c.json.temperature = 0.0;
  if (head == "json") {
    c.chunk_size = 1;
    c.action_dim = 2;
    c.state_dim = 0;
  }
  return c;
}

struct Example {
  Observation obs;
  torch::Tensor actions;  // [H, D] raw
  std::string command;
};

// Four examples that differ in image colour and instruction; each has its own action chunk.
std::vector<Example> dataset(const PolicyConfig& c) {
  const std::vector<std::array<std::uint8_t, 3>> colours = {
      {255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
  const std::vector<std::string> words = {"go to the red ball", "find the medical kit",
                                          "go to the ball", "move to it"};
  const std::vector<std::string> commands = {
      R"({"action": "move", "params": {"distance": 1.5}})",
      R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": false}})",
      R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": true}})",
      R"({"action": "move", "params": {"distance": 0.25}})"};
  std::vector<Example> out;
  for (int i = 0; i < 4; ++i) {
    Example e;
    Image img(20, 20, 3);  // resized to 16×16 by the policy
    for (int y = 0; y < 20; ++y) {
      for (int x = 0; x < 20; ++x) {
        for (int ch = 0; ch < 3; ++ch) img.at(x, y, ch) = colours[i][ch];
      }
    }
    e.obs.images["front"] = img;
    e.obs.instruction = words[i];
    if (c.state_dim > 0) e.obs.state = {0.1 * i, -0.2 * i, 0.3};
    e.actions = torch::linspace(-1.0 + 0.5 * i, 0.5 * i, c.chunk_size * c.action_dim)
                    .view({c.chunk_size, c.action_dim});
    e.command = commands[i];
    out.push_back(std::move(e));
  }
  return out;
}

std::shared_ptr<Policy> trained(const std::string& head, int steps) {
  // libtorch's global generator starts from a random seed in every process, and some draw of
  // this training still comes from it (found, not yet traced: the run was identical every time
  // while Policy::create seeded it): seed it here so the test is the same in every run.
  torch::manual_seed(0);
  PolicyConfig c = tiny_config(head);
  auto policy = Policy::create(c, testing::cached_command_tokenizer_json(), 3);
  auto data = dataset(policy->config());
  std::vector<Observation> obs;
  std::vector<torch::Tensor> acts;
  std::vector<std::string> cmds;
  for (auto& e : data) {
    obs.push_back(e.obs);
    acts.push_back(e.actions);
    cmds.push_back(e.command);
  }
  if (head != "json") {
    policy->fit_normalizers(
        torch::stack(acts),
        torch::tensor({0.0, 0.1, 0.2, 0.3, -0.2, 0.4}).view({2, 3}).repeat({1, 1}));
  }
  PolicyBatch batch =
      head == "json" ? policy->make_batch(obs, {}, cmds) : policy->make_batch(obs, acts);
  policy->model()->train();
  testing::train(
      {policy->model().get()}, steps, 3e-3, [&](int) { return policy->loss(batch); }, true);
  policy->model()->eval();
  {
    torch::NoGradGuard g;
    std::printf("%s: final training loss %.5f after %d steps\n", head.c_str(),
                policy->loss(batch).item<double>(), steps);
  }
  return policy;
}

class PolicyOverfit : public ::testing::TestWithParam<std::string> {};

TEST_P(PolicyOverfit, HeadFitsATinyImageTextDataset) {
  const std::string head = GetParam();
  auto policy = trained(head, head == "json"        ? 400
                              : head == "token"     ? 600
                              : head == "diffusion" ? 1500
                                                    : 1000);
  auto data = dataset(policy->config());
  auto state = policy->new_episode(1);
  for (const auto& e : data) {
    PolicyOutput out = policy->act(e.obs, state);
    if (head == "json") {
      EXPECT_EQ(out.command_text, e.command);
      continue;
    }
    ASSERT_EQ(out.chunk.actions.sizes(), e.actions.sizes());
    const double err = (out.chunk.actions - e.actions).abs().mean().item<double>();
    EXPECT_LT(err, 0.1) << head << " on '" << e.obs.instruction << "': " << out.chunk.actions;
  }
}

INSTANTIATE_TEST_SUITE_P(Heads, PolicyOverfit,
                         ::testing::Values("flow", "diffusion", "token", "json"));

TEST(PolicyCheckpoint, SaveLoadIsBitExactAndActsTheSame) {
  auto policy = trained("flow", 5);
  const fs::path dir = vla::testing::fresh_path("policy_roundtrip");
  policy->save(dir);
  for (const char* f :
       {"config.json", "model.safetensors", "tokenizer.json", "normalization.json"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  auto loaded = Policy::load(dir);
  auto a = policy->state_tensors();
  auto b = loaded->state_tensors();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].first, b[i].first);
    EXPECT_TRUE(torch::equal(a[i].second, b[i].second)) << a[i].first;
  }
  auto data = dataset(policy->config());
  auto s1 = policy->new_episode(9);
  auto s2 = loaded->new_episode(9);
  EXPECT_TRUE(torch::equal(policy->act(data[0].obs, s1).chunk.actions,
                           loaded->act(data[0].obs, s2).chunk.actions));
}

TEST(PolicyCheckpoint, StrictLoadNamesRenamedAndMisshapedTensors) {
  auto policy = trained("flow", 1);
  const fs::path dir = vla::testing::fresh_path("policy_strict");
  policy->save(dir);
  auto tensors = safetensors::load(dir / "model.safetensors");
  const std::string victim = "backbone.model.layers.1.self_attn.q_proj.weight";
  ASSERT_TRUE(tensors.count(victim));
  safetensors::NamedTensors renamed;
  for (auto& [name, t] : tensors) {
    renamed.emplace_back(name == victim ? "backbone.model.layers.1.self_attn.query.weight" : name,
                         t.clone());
  }
  safetensors::save(dir / "model.safetensors", renamed);
  try {
    Policy::load(dir);
    FAIL() << "a renamed tensor loaded";
  } catch (const vla::Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing tensor '" + victim + "'"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(
                  "unexpected tensor 'backbone.model.layers.1.self_attn.query.weight'"),
              std::string::npos)
        << e.what();
  }
  safetensors::NamedTensors misshaped;
  for (auto& [name, t] : tensors)
    misshaped.emplace_back(name, name == victim ? t.narrow(0, 0, 8).clone() : t.clone());
  safetensors::save(dir / "model.safetensors", misshaped);
  try {
    Policy::load(dir);
    FAIL() << "a mis-shaped tensor loaded";
  } catch (const vla::Error& e) {
    EXPECT_NE(std::string(e.what()).find("tensor '" + victim + "' is [8, 32]"), std::string::npos)
        << e.what();
  }
}

TEST(PolicyConfigTest, PresetsValidateAndUnknownHeadListsKnownOnes) {
  for (const char* h : {"flow", "diffusion", "token", "json"}) {
    PolicyConfig preset = PolicyConfig::preset(h);
    if (std::string(h) != "json") preset.state_dim = 8;
    auto p = Policy::create(preset, testing::cached_command_tokenizer_json());
    const auto report = p->parameters();
    // docs/models.md lists these; the defaults must stay trainable on 2 CPU cores.
    std::printf("preset %-9s params %s (%lld)\n", h, report.to_string().c_str(),
                static_cast<long long>(report.total));
    EXPECT_LT(report.total, 20'000'000);
    EXPECT_EQ(report.trainable, report.total);
  }
  PolicyConfig c = tiny_config("flow");
  c.head = "magic";
  try {
    c.validate();
    FAIL();
  } catch (const vla::Error& e) {
    EXPECT_NE(std::string(e.what()).find("flow, diffusion, token, json"), std::string::npos);
  }
  PolicyConfig back = config::from_json<PolicyConfig>(config::to_json(tiny_config("token")), "t");
  EXPECT_EQ(back.token.bins, 256);
  EXPECT_EQ(back.backbone.num_kv_heads, 2);
  EXPECT_EQ(back.resolved_action_normalization(), "quantile");
}

}  // namespace
}  // namespace vla::policy
