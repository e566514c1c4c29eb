// Parity of libvla's policies with the PyTorch-eager reference (bench/reference/vla_reference.py)
// on fixed inputs: tiny random-weight flow and token policies are saved with the exact tensors
// act() consumed (images, state, instruction ids, the flow noise); the reference recomputes the
// actions and the prefix keys/values in Python. Skipped only when python3 cannot import torch.
#include <gtest/gtest.h>

#include <filesystem>

#include "harness/fixtures.h"
#include "harness/python_reference.h"
#include "harness/reference_case.h"
#include "vla/core/error.h"

namespace vla::bench {
namespace {

constexpr double kParityTolerance = 1e-4;

std::filesystem::path tmp_dir(const std::string& name) {
  auto dir = std::filesystem::path(VLA_TEST_TMP_DIR) / "parity" / name;
  std::filesystem::remove_all(dir);
  return dir;
}

void expect_parity(const std::string& head) {
  std::string why;
  if (!python_has_torch(&why)) GTEST_SKIP() << why;
  auto config = tiny_config(head);
  auto policy = make_bench_policy(config, 3);
  auto rc = write_reference_case(*policy, bench_observation(config), 11, tmp_dir(head));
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

// The dumped noise is the draw act() makes: replaying the case with the same seed gives the same
// actions, and a different seed does not (so the reference really compares the noise path).
TEST(ReferenceParity, DumpedNoiseIsActsDraw) {
  auto config = tiny_config("flow");
  auto policy = make_bench_policy(config, 3);
  auto obs = bench_observation(config);
  auto rc = write_reference_case(*policy, obs, 11, tmp_dir("noise"));
  auto same = policy->new_episode(11);
  auto other = policy->new_episode(12);
  EXPECT_TRUE(torch::allclose(policy->act(obs, same).chunk.actions, rc.actions));
  EXPECT_FALSE(torch::allclose(policy->act(obs, other).chunk.actions, rc.actions));
}

TEST(ReferenceParity, RejectsNondeterministicHeads) {
  auto config = tiny_config("diffusion");
  auto policy = make_bench_policy(config, 3);
  EXPECT_THROW(write_reference_case(*policy, bench_observation(config), 1, tmp_dir("diffusion")),
               Error);
}

}  // namespace
}  // namespace vla::bench
