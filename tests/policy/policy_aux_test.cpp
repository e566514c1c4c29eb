// Privileged auxiliary targets (PolicyConfig::aux_state_dims): training observations carry
// values after the state that the policy predicts from its camera tokens and never reads.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "test_util.h"
#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/policy/policy.h"

namespace vla::policy {
namespace {

// A 16 × 16 image, dark but for a bright 4 × 4 square with its corner at (x, y).
Observation square_at(int x, int y) {
  Observation obs;
  Image img(16, 16, 3);
  for (int v = 0; v < 16; ++v) {
    for (int u = 0; u < 16; ++u) {
      const bool in = u >= x && u < x + 4 && v >= y && v < y + 4;
      for (int c = 0; c < 3; ++c) img.at(u, v, c) = in ? 250 : 20;
    }
  }
  obs.images["front"] = img;
  obs.instruction = "go to the red ball";
  return obs;
}

PolicyConfig aux_config() {
  PolicyConfig c = testing::tiny_policy_config("flow");
  c.state_dim = 2;
  c.aux_state_dims = 2;
  c.validate();
  return c;
}

TEST(PolicyAux, BatchesSplitTheTargetsOffTheStateAndActNeedsNone) {
  auto p = Policy::create(aux_config(), testing::cached_command_tokenizer_json(), 1);
  Observation a = square_at(2, 3), b = square_at(9, 5);
  a.state = {0.1, 0.2, 7.0, 8.0};  // state, then the two targets
  b.state = {0.3, 0.4, 9.0, 10.0};
  const PolicyBatch batch = p->make_batch({a, b});
  EXPECT_TRUE(torch::allclose(batch.state, torch::tensor({{0.1f, 0.2f}, {0.3f, 0.4f}})));
  ASSERT_TRUE(batch.aux_targets.defined());
  EXPECT_TRUE(torch::allclose(batch.aux_targets, torch::tensor({{7.0f, 8.0f}, {9.0f, 10.0f}})));
  b.state = {0.3, 0.4};  // an observation without the targets: the batch has none
  EXPECT_FALSE(p->make_batch({a, b}).aux_targets.defined());
  b.state = {0.3, 0.4, 9.0};
  try {
    p->make_batch({b});
    ADD_FAILURE() << "a state of 3 values was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("or 4 with its 2 auxiliary targets"), std::string::npos)
        << e.what();
  }
  // act() runs on the plain state.
  p->model()->eval();
  b.state = {0.3, 0.4};
  EpisodeState s = p->new_episode(0);
  EXPECT_EQ(p->act(b, s).chunk.actions.size(0), aux_config().chunk_size);

  // The normalizers split likewise: the state's fit on the first columns, the targets' on the
  // rest.
  p->fit_normalizers(torch::zeros({2, aux_config().chunk_size, aux_config().action_dim}),
                     torch::tensor({{0.0f, 0.0f, 2.0f, 4.0f}, {2.0f, 2.0f, 4.0f, 8.0f}}));
  EXPECT_NEAR(p->model()->state_normalizer->mean[0].item<double>(), 1.0, 1e-6);
  EXPECT_NEAR(p->model()->aux_normalizer->mean[1].item<double>(), 6.0, 1e-6);

  PolicyConfig bad = aux_config();
  bad.cameras.clear();
  EXPECT_NE(testing::validation_error(bad).find("aux_state_dims"), std::string::npos);
  bad = aux_config();
  bad.aux_weight = -1.0;
  EXPECT_NE(testing::validation_error(bad).find("aux_weight"), std::string::npos);
}

// The auxiliary loss joins the action loss, and training on it teaches the vision side where the
// square is: its prediction error on held-out positions falls well below predicting the mean.
TEST(PolicyAux, TrainingOnTheTargetsLearnsWhereTheSquareIs) {
  torch::manual_seed(0);
  auto p = Policy::create(aux_config(), testing::cached_command_tokenizer_json(), 2);
  const torch::Tensor chunk = torch::zeros({aux_config().chunk_size, aux_config().action_dim});
  auto sample = [&](Rng& rng) {
    const int x = static_cast<int>(rng.uniform_int(0, 12)),
              y = static_cast<int>(rng.uniform_int(0, 12));
    Observation o = square_at(x, y);
    o.state = {0.0, 0.0, static_cast<double>(x), static_cast<double>(y)};
    return o;
  };
  Rng rng(5);
  std::vector<Observation> all;
  for (int i = 0; i < 64; ++i) all.push_back(sample(rng));
  torch::Tensor states = torch::zeros({64, 4});
  for (int i = 0; i < 64; ++i) {
    for (int k = 0; k < 4; ++k)
      states[i][k] = all[static_cast<std::size_t>(i)].state[static_cast<std::size_t>(k)];
  }
  p->fit_normalizers(torch::zeros({64, aux_config().chunk_size, aux_config().action_dim}), states);

  std::vector<Observation> held_out;
  for (int i = 0; i < 16; ++i) held_out.push_back(sample(rng));
  auto held_out_error = [&] {
    torch::NoGradGuard g;
    const PolicyBatch b = p->make_batch(held_out);
    torch::Tensor cams;
    p->encode_prefix(b, /*need_hidden=*/false, &cams);
    return p->aux_loss(cams, b.aux_targets).item<double>();
  };
  {  // the aux term is part of the training loss
    const std::vector<torch::Tensor> chunks(2, chunk);
    PolicyBatch with = p->make_batch({all[0], all[1]}, chunks);
    PolicyBatch without = with;
    without.aux_targets = torch::Tensor();
    EXPECT_GT(p->loss(with, at::detail::createCPUGenerator(3)).item<double>(),
              p->loss(without, at::detail::createCPUGenerator(3)).item<double>());
  }
  const double before = held_out_error();
  torch::optim::Adam opt(p->model()->parameters(), torch::optim::AdamOptions(3e-3));
  p->model()->train();
  for (int step = 0; step < 400; ++step) {
    std::vector<Observation> obs;
    std::vector<torch::Tensor> chunks;
    for (int k = 0; k < 16; ++k) {
      obs.push_back(all[static_cast<std::size_t>((step * 16 + k) % 64)]);
      chunks.push_back(chunk);
    }
    opt.zero_grad();
    p->loss(p->make_batch(obs, chunks), at::detail::createCPUGenerator(step)).backward();
    opt.step();
  }
  p->model()->eval();
  // Normalized targets: predicting their mean scores about 1.
  const double after = held_out_error();
  EXPECT_LT(after, 0.3) << "before training " << before;

  // estimate_aux reads out in the targets' own units (pixels): nearer the held-out squares'
  // corners than their mean is (normalized values, about 0 ± 1, would be several pixels off).
  torch::NoGradGuard g;
  const PolicyBatch b = p->make_batch(held_out);
  const torch::Tensor estimate = p->estimate_aux(b);
  ASSERT_EQ(estimate.sizes(), b.aux_targets.sizes());
  const double error = (estimate - b.aux_targets).abs().mean().item<double>();
  const double spread = (b.aux_targets - b.aux_targets.mean(0)).abs().mean().item<double>();
  EXPECT_LT(error, 0.8 * spread) << "spread " << spread << " px";
}

// aux_token: the readout's prediction enters the prefix as one more token, which the action loss
// trains (aux_proj) without reaching back into the readout (its gradient is stopped there).
TEST(PolicyAux, AuxTokenFeedsThePredictionToTheActionsButNotTheirGradient) {
  PolicyConfig c = aux_config();
  c.aux_token = true;
  c.aux_weight = 0.0;  // the action loss alone
  c.validate();
  auto p = Policy::create(c, testing::cached_command_tokenizer_json(), 2);
  auto plain = Policy::create(aux_config(), testing::cached_command_tokenizer_json(), 2);
  Observation a = square_at(2, 3), b = square_at(9, 5);
  a.state = {0.1, 0.2, 7.0, 8.0};
  b.state = {0.3, 0.4, 9.0, 10.0};
  const std::vector<torch::Tensor> chunks(2, torch::zeros({c.chunk_size, c.action_dim}));
  const PolicyBatch batch = p->make_batch({a, b}, chunks);
  EXPECT_EQ(p->encode_prefix(batch).length(), plain->encode_prefix(batch).length() + 1);
  p->loss(batch).backward();
  const auto named = p->model()->named_parameters();
  ASSERT_TRUE(named["aux_proj.weight"].grad().defined());
  EXPECT_GT(named["aux_proj.weight"].grad().abs().sum().item<double>(), 0.0);
  for (const auto& [name, t] : named.pairs()) {
    if (name.rfind("aux_head.", 0) == 0 || name == "aux_queries") {
      EXPECT_TRUE(!t.grad().defined() || t.grad().abs().sum().item<double>() == 0.0)
          << name << " was trained by the action loss";
    }
  }
  // act() needs no targets, and the token follows the image: another square, another chunk.
  p->model()->eval();
  a.state = {0.1, 0.2};
  b.state = {0.1, 0.2};
  EpisodeState s1 = p->new_episode(5), s2 = p->new_episode(5);
  EXPECT_FALSE(torch::equal(p->act(a, s1).chunk.actions, p->act(b, s2).chunk.actions));

  PolicyConfig bad = aux_config();
  bad.aux_state_dims = 0;
  bad.aux_token = true;
  EXPECT_NE(testing::validation_error(bad).find("aux_token"), std::string::npos);
}

}  // namespace
}  // namespace vla::policy
