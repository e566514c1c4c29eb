// Parity of libvla's policies with the PyTorch-eager reference (bench/reference/vla_reference.py)
// on fixed inputs: tiny random-weight flow and token policies are saved with the exact tensors
// act() consumed (images, state, instruction ids, the flow noise); the reference recomputes the
// actions and the prefix keys/values in Python, and the token head's training loss on a batch.
// Skipped only when python3 cannot import torch.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "harness/fixtures.h"
#include "harness/python_reference.h"
#include "harness/reference_case.h"
#include "tests/support/temp_dir.h"
#include "vla/core/error.h"

namespace vla::bench {
namespace {

constexpr double kParityTolerance = 1e-4;

using vla::testing::fresh_path;

void expect_parity(const std::string& head) {
  std::string why;
  if (!python_has_torch(&why)) GTEST_SKIP() << why;
  auto config = tiny_config(head);
  auto policy = make_bench_policy(config, 3);
  auto rc =
      write_reference_case(*policy, bench_observation(config), 11, fresh_path("parity/" + head));
  auto report = run_python_reference(rc, {});
  ASSERT_TRUE(report.contains("max_abs_diff")) << report.dump();
  EXPECT_LT(report["kv_max_abs_diff"].get<double>(), kParityTolerance) << report.dump();
  EXPECT_LT(report["max_abs_diff"].get<double>(), kParityTolerance) << report.dump();
  const auto& actions = report["actions"];
  ASSERT_EQ(static_cast<std::int64_t>(actions.size()), rc.actions.numel());
  // The actions are not trivially equal (e.g. all the normalizer mean).
  EXPECT_GT(rc.actions.std().item<double>(), 1e-3);
}

TEST(ReferenceParity, FlowMatchesPyTorchEager) {
  expect_parity("flow");
}
TEST(ReferenceParity, TokenMatchesPyTorchEager) {
  expect_parity("token");
}

// The token training loss on a batch of 5 distinct observations, libvla vs the reference: the
// instructions have different lengths (so each row pads differently) and the states differ.
// Returns {libvla's loss, the reference's |difference|}.
std::pair<double, double> token_train_loss(double first_step_weight, const std::string& name) {
  auto config = tiny_config("token");
  config.token.first_step_weight = first_step_weight;
  config.validate();
  auto policy = make_bench_policy(config, 3);
  std::vector<Observation> observations;
  const char* instructions[] = {"go to the medical kit", "drive to the red ball",
                                "go to the medical kit and stop next to it", "stop", "go"};
  for (int i = 0; i < 5; ++i) {
    Observation obs = bench_observation(config);
    obs.instruction = instructions[i];
    for (auto& s : obs.state) s *= 1.0 + i;
    observations.push_back(obs);
  }
  auto text_valid = policy->make_batch(observations).text_valid;
  // Padding really differs across the batch (the rows' valid counts are not all equal).
  const auto counts = text_valid.sum(1);
  EXPECT_LT(counts.min().item<std::int64_t>(), counts.max().item<std::int64_t>()) << text_valid;
  const auto dir = fresh_path("parity/" + name);
  auto rc = write_reference_case(*policy, observations[0], 11, dir);
  ReferenceOptions ro;
  ro.train_batch = 5;
  ro.train_iters = 1;
  ro.train_inputs = (dir / "train.safetensors").string();
  const double loss = write_train_case(*policy, observations, ro.train_inputs);
  auto report = run_python_reference(rc, ro);
  if (!report.contains("train") || !report["train"].contains("loss_abs_diff")) {
    ADD_FAILURE() << "no training loss in the reference's report: " << report.dump();
    return {loss, 1e9};
  }
  return {loss, report["train"]["loss_abs_diff"].get<double>()};
}

TEST(ReferenceParity, TokenTrainingLossMatchesWithPaddingAcrossTheBatch) {
  std::string why;
  if (!python_has_torch(&why)) GTEST_SKIP() << why;
  EXPECT_LT(token_train_loss(1.0, "train_padding").second, kParityTolerance);
}

// configs/nav_tokens.yaml trains with first_step_weight 8 (`vla bench` measures it at batch 16);
// the reference must weight the first step's tokens as TokenHead::loss does.
TEST(ReferenceParity, TokenTrainingLossMatchesWithFirstStepWeight) {
  std::string why;
  if (!python_has_torch(&why)) GTEST_SKIP() << why;
  const auto [plain, plain_diff] = token_train_loss(1.0, "train_w1");
  const auto [weighted, weighted_diff] = token_train_loss(8.0, "train_w8");
  EXPECT_GT(std::abs(weighted - plain), 1e-3) << "the weight must change the loss";
  EXPECT_LT(weighted_diff, kParityTolerance) << "libvla loss " << weighted;
}

// The dumped noise is the draw act() makes: replaying the case with the same seed gives the same
// actions, and a different seed does not (so the reference really compares the noise path).
TEST(ReferenceParity, DumpedNoiseIsActsDraw) {
  auto config = tiny_config("flow");
  auto policy = make_bench_policy(config, 3);
  auto obs = bench_observation(config);
  auto rc = write_reference_case(*policy, obs, 11, fresh_path("parity/noise"));
  auto same = policy->new_episode(11);
  auto other = policy->new_episode(12);
  EXPECT_TRUE(torch::allclose(policy->act(obs, same).chunk.actions, rc.actions));
  EXPECT_FALSE(torch::allclose(policy->act(obs, other).chunk.actions, rc.actions));
}

TEST(ReferenceParity, RejectsNondeterministicHeads) {
  auto config = tiny_config("diffusion");
  auto policy = make_bench_policy(config, 3);
  EXPECT_THROW(
      write_reference_case(*policy, bench_observation(config), 1, fresh_path("parity/diffusion")),
      Error);
}

}  // namespace
}  // namespace vla::bench
