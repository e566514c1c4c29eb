// The training step of whole policies with the fused training ops (vla/nn/training_ops.h) vs the
// eager modules: the same loss and the same gradient for every parameter, within float rounding,
// for the tiny configs of every head (flow, the two-camera tabletop flow, token, diffusion, json).
// Checkpoint parameter names are those of the eager modules (the fused path adds none).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>
#include <vector>

#include "harness/fixtures.h"
#include "vla/core/json_command.h"
#include "vla/nn/training_ops.h"

namespace vla::bench {
namespace {

struct Grads {
  double loss = 0;
  std::vector<std::string> names;
  std::vector<torch::Tensor> grads;
};

Grads loss_and_grads(policy::Policy& p, const policy::PolicyBatch& batch, bool fused) {
  nn::set_fused_training(fused);
  Grads g;
  for (auto& item : p.model()->named_parameters()) item.value().mutable_grad().reset();
  torch::manual_seed(21);  // the same noise, time and dropout draws on both paths
  torch::Tensor loss = p.loss(batch);
  loss.backward();
  g.loss = loss.item<double>();
  for (auto& item : p.model()->named_parameters()) {
    if (!item.value().requires_grad()) continue;
    g.names.push_back(item.key());
    const torch::Tensor& gr = item.value().grad();
    g.grads.push_back(gr.defined() ? gr.clone() : torch::zeros_like(item.value()));
  }
  return g;
}

void check(const policy::PolicyConfig& c) {
  auto p = make_bench_policy(c, 5);
  p->model()->train();
  const std::int64_t b = 3;
  std::vector<Observation> obs(static_cast<std::size_t>(b), bench_observation(c));
  std::vector<torch::Tensor> actions;
  std::vector<std::string> commands;
  torch::manual_seed(4);
  for (std::int64_t i = 0; i < b; ++i) {
    if (c.head == "json") {
      commands.push_back(
          JsonCommand{JsonCommand::Kind::kMove, 0.25 * (i + 1), 0, false}.to_json_text());
    } else {
      actions.push_back(torch::randn({c.chunk_size, c.action_dim}));
    }
  }
  const policy::PolicyBatch batch = p->make_batch(obs, actions, commands);
  const Grads eager = loss_and_grads(*p, batch, false);
  const Grads fused = loss_and_grads(*p, batch, true);
  nn::set_fused_training(true);
  EXPECT_NEAR(eager.loss, fused.loss, 1e-5 * std::max(1.0, std::abs(eager.loss))) << c.head;
  ASSERT_EQ(eager.names, fused.names);
  ASSERT_FALSE(eager.grads.empty());
  int nonzero = 0;
  for (std::size_t i = 0; i < eager.grads.size(); ++i) {
    const double scale = std::max(1e-3, eager.grads[i].abs().max().item<double>());
    const double diff = (eager.grads[i] - fused.grads[i]).abs().max().item<double>();
    EXPECT_LE(diff, 1e-4 * scale) << c.head << ": " << eager.names[i];
    if (eager.grads[i].abs().max().item<double>() > 0) ++nonzero;
  }
  EXPECT_GT(nonzero, static_cast<int>(eager.grads.size()) / 2) << c.head;  // the loss reaches them
}

TEST(FusedTrainingParity, FlowPolicyLossAndGradients) {
  check(tiny_config("flow"));
}

TEST(FusedTrainingParity, TwoCameraTabletopFlowLossAndGradients) {
  check(tiny_tabletop_config());
}

TEST(FusedTrainingParity, TokenPolicyLossAndGradients) {
  check(tiny_config("token"));
}

TEST(FusedTrainingParity, DiffusionPolicyLossAndGradients) {
  check(tiny_config("diffusion"));
}

TEST(FusedTrainingParity, JsonPolicyLossAndGradients) {
  check(tiny_config("json"));
}

}  // namespace
}  // namespace vla::bench
