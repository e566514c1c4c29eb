// Policy features beyond the action head: the config's one field list (YAML and config.json),
// LoRA adapters that survive save/load, and free-text answers (captioning / VQA) trained
// through the backbone's LM head.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>

#include "test_util.h"
#include "tests/support/temp_dir.h"
#include "vla/core/config.h"
#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/policy/policy.h"

namespace vla::policy {
namespace {

namespace fs = std::filesystem;

Observation coloured(std::uint8_t r, std::uint8_t g, std::uint8_t b, const std::string& text) {
  Observation obs;
  Image img(16, 16, 3);
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 16; ++x) {
      img.at(x, y, 0) = r;
      img.at(x, y, 1) = g;
      img.at(x, y, 2) = b;
    }
  }
  obs.images["front"] = img;
  obs.instruction = text;
  return obs;
}

TEST(PolicyConfigBinding, YamlOverridesAndConfigJsonShareOneFieldList) {
  YAML::Node root = config::parse_yaml(
      "head: token\nbackbone: {num_hidden_layers: 2}\nlora: {rank: 8, alpha: 16}\n", "p.yaml");
  config::apply_override(root, "token.bins=64");
  const auto c = config::from_yaml<PolicyConfig>(root, "p.yaml");
  EXPECT_EQ(c.head, "token");
  EXPECT_EQ(c.backbone.num_layers, 2);
  EXPECT_EQ(c.token.bins, 64);
  EXPECT_EQ(c.lora.rank, 8);
  EXPECT_EQ(c.lora.alpha, 16.0);
  // Through config.json and back: the same effective config.
  const auto back = config::from_json<PolicyConfig>(config::to_json(c), "config.json");
  EXPECT_EQ(config::dump(back), config::dump(c));

  try {
    config::from_yaml<PolicyConfig>(config::parse_yaml("backbone: {num_layers: 2}\n", "p.yaml"),
                                    "p.yaml");
    FAIL() << "unknown key accepted";
  } catch (const Error& e) {
    // The Hugging Face name is the key; the message names the bad one and the file.
    EXPECT_NE(std::string(e.what()).find("backbone.num_layers"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("p.yaml"), std::string::npos) << e.what();
  }
  nlohmann::json future = config::to_json(c);
  future["format_version"] = kPolicyFormatVersion + 1;
  EXPECT_THROW(config::from_json<PolicyConfig>(future, "config.json"), Error);
}

TEST(PolicyLora, AdaptersRoundTripThroughSaveAndLoad) {
  auto policy = Policy::create(testing::tiny_policy_config("flow"),
                               testing::cached_command_tokenizer_json(), 1);
  nn::LoraConfig lora;
  lora.rank = 4;
  lora.alpha = 8;
  lora.target_modules = {"q_proj", "v_proj", "gate_proj", "up_proj", "down_proj"};
  const auto adapted = policy->enable_lora(lora, 2);
  EXPECT_FALSE(adapted.empty());
  EXPECT_EQ(policy->config().lora.rank, 4);
  const auto report = policy->parameters();
  EXPECT_LT(report.trainable, report.total / 4);  // only adapters train
  {
    torch::NoGradGuard g;  // non-zero B so the adapters change the output
    for (auto& p : policy->model()->named_parameters()) {
      if (p.key().find("lora_B") != std::string::npos) p.value().normal_(0, 0.1);
    }
  }
  const fs::path dir = vla::testing::fresh_path("policy_lora_text_lora");
  policy->save(dir);
  auto loaded = Policy::load(dir);
  EXPECT_EQ(loaded->config().lora.rank, 4);
  EXPECT_EQ(loaded->config().lora.target_modules, lora.target_modules);
  auto a = policy->state_tensors(), b = loaded->state_tensors();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].first, b[i].first);
    EXPECT_TRUE(torch::equal(a[i].second, b[i].second)) << a[i].first;
  }
  policy->model()->eval();
  const Observation obs = coloured(200, 10, 10, "go to the red ball");
  auto s1 = policy->new_episode(5), s2 = loaded->new_episode(5);
  EXPECT_TRUE(torch::equal(policy->act(obs, s1).chunk.actions, loaded->act(obs, s2).chunk.actions));
  EXPECT_THROW(policy->enable_lora(lora), Error);  // once per policy
}

TEST(PolicyText, LearnsToAnswerQuestionsAboutTheImage) {
  auto policy = Policy::create(testing::tiny_policy_config("json"),
                               testing::cached_command_tokenizer_json(), 3);
  // The answer depends on the image (same question, different colours) and on the question.
  const std::vector<Observation> obs = {
      coloured(255, 0, 0, "go to the ball"), coloured(0, 0, 255, "go to the ball"),
      coloured(255, 0, 0, "find the medical kit"), coloured(0, 0, 255, "find the medical kit")};
  const std::vector<std::string> answers = {"red ball", "to the ball", "medical kit", "move"};
  PolicyBatch batch = policy->make_text_batch(obs, answers);
  ASSERT_TRUE(batch.answer_ids.defined());
  policy->model()->train();
  const double before = policy->text_loss(batch).item<double>();
  testing::train(
      {policy->model().get()}, 250, 3e-3, [&](int) { return policy->text_loss(batch); }, true);
  policy->model()->eval();
  const double after = policy->text_loss(batch).item<double>();
  EXPECT_LT(after, before / 20) << before << " -> " << after;
  for (std::size_t i = 0; i < obs.size(); ++i) EXPECT_EQ(policy->answer(obs[i]), answers[i]);
  EXPECT_THROW(policy->make_text_batch(obs, {"one"}), Error);
}

// Caption / QA sets carry no robot state: a policy with proprioception reads its state
// normalizer's mean for them, in training batches and when answering; act() still refuses.
TEST(PolicyText, AnObservationWithoutStateReadsTheTypicalState) {
  PolicyConfig c = testing::tiny_policy_config("json");
  c.state_dim = 3;
  auto policy = Policy::create(c, testing::cached_command_tokenizer_json(), 3);
  policy->fit_normalizers(torch::randn({8, 1, 2}),
                          torch::tensor({{1.0, 2.0, 3.0}, {3.0, 4.0, 5.0}}));
  const Observation no_state = coloured(255, 0, 0, "go to the ball");
  const PolicyBatch batch = policy->make_text_batch({no_state}, {"red ball"});
  ASSERT_TRUE(batch.state.defined());
  EXPECT_TRUE(
      torch::allclose(batch.state, torch::tensor({{2.0, 3.0, 4.0}}).to(batch.state.dtype())))
      << batch.state;
  policy->model()->eval();
  EXPECT_NO_THROW(policy->answer(no_state));
  auto episode = policy->new_episode(1);
  EXPECT_THROW(policy->act(no_state, episode), Error);
}

// relative_action_dims: the model predicts those dims minus the state; act() adds it back, the
// loss and the fitted normalizer read the relative values.
TEST(PolicyRelativeActions, TheModelSeesActionsMinusTheStateAndActAddsItBack) {
  PolicyConfig absolute = testing::tiny_policy_config("flow");
  absolute.state_dim = 3;
  PolicyConfig relative = absolute;
  relative.relative_action_dims = {0};
  auto a = Policy::create(absolute, testing::cached_command_tokenizer_json(), 4);
  auto r = Policy::create(relative, testing::cached_command_tokenizer_json(), 4);  // same weights
  a->model()->eval();
  r->model()->eval();
  Observation obs = coloured(10, 200, 10, "go to the red ball");
  obs.state = {0.75, -2.0, 0.5};
  EpisodeState sa = a->new_episode(3), sr = r->new_episode(3);
  const torch::Tensor ca = a->act(obs, sa).chunk.actions, cr = r->act(obs, sr).chunk.actions;
  EXPECT_TRUE(torch::allclose(cr.select(1, 0), ca.select(1, 0) + 0.75, 1e-5, 1e-6));
  EXPECT_TRUE(torch::equal(cr.select(1, 1), ca.select(1, 1)));

  // The loss of the relative policy on absolute targets is the absolute policy's on targets
  // minus the state (the same noise).
  const torch::Tensor chunk = torch::randn({4, 2});
  torch::Tensor shifted = chunk.clone();
  shifted.select(1, 0) -= 0.75;
  const PolicyBatch br = r->make_batch({obs}, {chunk}), ba = a->make_batch({obs}, {shifted});
  const double lr = r->loss(br, at::detail::createCPUGenerator(9)).item<double>();
  const double la = a->loss(ba, at::detail::createCPUGenerator(9)).item<double>();
  EXPECT_NEAR(lr, la, 1e-6);

  // The normalizer is fitted to the relative values: dim 0 is the target minus the state.
  const torch::Tensor actions = torch::tensor({{{2.0f, 1.0f}}, {{4.0f, 3.0f}}});  // [2, 1, 2]
  const torch::Tensor states = torch::tensor({{1.0f, 0.0f, 0.0f}, {5.0f, 0.0f, 0.0f}});
  r->fit_normalizers(actions, states);
  const torch::Tensor mean = r->model()->action_normalizer->mean;
  EXPECT_NEAR(mean[0].item<double>(), 0.0, 1e-6);  // (2 − 1 + 4 − 5) / 2
  EXPECT_NEAR(mean[1].item<double>(), 2.0, 1e-6);

  relative.relative_action_dims = {2};  // action_dim is 2
  const std::string err = testing::validation_error(relative);
  EXPECT_NE(err.find("relative_action_dims: 2"), std::string::npos) << err;
}

// Latent-action caching: with latent_every = 2 the second call acts on the first call's prefix,
// so it gives what acting on the first observation again would (the same noise stream).
TEST(PolicyThinking, LatentEveryReusesThePrefixBetweenEncodings) {
  auto policy = vla::testing::tiny_policy("flow");
  const Observation red = coloured(255, 0, 0, "go to the red ball");
  const Observation blue = coloured(0, 0, 255, "go to the red ball");
  const Observation green = coloured(0, 255, 0, "go to the red ball");
  ThinkingOptions cached;
  cached.latent_every = 2;
  EpisodeState c = policy->new_episode(5, cached), plain = policy->new_episode(5);
  EXPECT_TRUE(
      torch::equal(policy->act(red, c).chunk.actions, policy->act(red, plain).chunk.actions));
  EXPECT_TRUE(
      torch::equal(policy->act(blue, c).chunk.actions, policy->act(red, plain).chunk.actions));
  EXPECT_TRUE(
      torch::equal(policy->act(green, c).chunk.actions, policy->act(green, plain).chunk.actions));
  cached.latent_every = 0;
  EXPECT_THROW(policy->new_episode(1, cached), Error);
  cached.latent_every = 2;
  EXPECT_THROW(vla::testing::tiny_policy("json")->new_episode(1, cached), Error);
}

// Think-before-act: the policy's own answer to the instruction is appended to it before the
// prefix its action head reads; the answer is re-written every `every` calls, cached between.
TEST(PolicyThinking, ActsOnTheInstructionWithItsOwnResponseCachedBetweenReasoningCalls) {
  auto policy = Policy::create(testing::tiny_policy_config("flow"),
                               testing::cached_command_tokenizer_json(), 3);
  const Observation obs = coloured(255, 0, 0, "go to the ball");
  const PolicyBatch batch = policy->make_text_batch({obs}, {"red ball"});
  policy->model()->train();
  testing::train(
      {policy->model().get()}, 150, 3e-3, [&](int) { return policy->text_loss(batch); }, true);
  policy->model()->eval();
  ASSERT_EQ(policy->answer(obs, 24), "red ball");

  ThinkingOptions thinking;
  thinking.enabled = true;
  thinking.every = 2;
  EpisodeState state = policy->new_episode(7, thinking);
  std::vector<bool> fresh;
  std::vector<torch::Tensor> chunks;
  for (int call = 0; call < 3; ++call) {
    const PolicyOutput out = policy->act(obs, state);
    EXPECT_EQ(out.thought, "red ball");
    fresh.push_back(out.thought_fresh);
    chunks.push_back(out.chunk.actions);
  }
  EXPECT_EQ(fresh, (std::vector<bool>{true, false, true}));
  // The same actions as a policy told "go to the ball red ball" without thinking.
  Observation told = obs;
  told.instruction = with_thought(obs.instruction, "red ball");
  EpisodeState plain = policy->new_episode(7);
  for (const torch::Tensor& c : chunks) {
    EXPECT_TRUE(torch::equal(c, policy->act(told, plain).chunk.actions));
  }
  EpisodeState unthinking = policy->new_episode(7);
  EXPECT_FALSE(torch::equal(chunks[0], policy->act(obs, unthinking).chunk.actions));

  thinking.every = 0;
  EXPECT_THROW(policy->new_episode(1, thinking), Error);
  thinking.every = 1;
  auto json = Policy::create(testing::tiny_policy_config("json"),
                             testing::cached_command_tokenizer_json(), 3);
  EXPECT_THROW(json->new_episode(1, thinking), Error);  // its text is its action
}

}  // namespace
}  // namespace vla::policy
