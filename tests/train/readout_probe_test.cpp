// A measurement run by hand (not in CI; DISABLED_ keeps it out of ctest), for
// docs/experiments/instruct.md: the auxiliary readout's error on recorded episodes, by step.
// It asks whether the readout finds the object in the image or infers it from where the
// expert's arm is heading (the error then falls as the arm approaches the object).
//
//   VLA_PROBE_CHECKPOINT=runs/X/checkpoints/step_N VLA_PROBE_DATA=DIR \
//     build/tests/train/train_tests --gtest_also_run_disabled_tests \
//     --gtest_filter=ReadoutProbe.DISABLED_ErrorByStep
//
// DIR: episodes recorded with the targets (tabletop: --setting privileged_state=1); every third
// step of every episode is read.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "vla/data/episode_dataset.h"
#include "vla/policy/policy.h"

namespace vla::train {
namespace {

TEST(ReadoutProbe, DISABLED_ErrorByStep) {
  const char* checkpoint = std::getenv("VLA_PROBE_CHECKPOINT");
  const char* data_dir = std::getenv("VLA_PROBE_DATA");
  if (!checkpoint || !data_dir) GTEST_SKIP() << "set VLA_PROBE_CHECKPOINT and VLA_PROBE_DATA";
  torch::set_num_threads(1);
  torch::NoGradGuard no_grad;
  const auto policy = policy::Policy::load(checkpoint);
  ASSERT_GT(policy->config().aux_state_dims, 1) << "the checkpoint has no auxiliary readout";
  const data::EpisodeReader reader(data_dir);
  constexpr std::array<int, 7> kEdges = {0, 1, 5, 15, 30, 60, 1 << 30};
  std::array<double, 6> sum_x{}, sum_y{};
  std::array<int, 6> frames{};
  for (int i = 0; i < reader.size(); ++i) {
    const data::Episode ep = reader.read(i);
    for (std::size_t t = 0; t < ep.states.size(); t += 3) {
      Observation o;
      for (const auto& cam : policy->config().cameras) o.images[cam] = ep.cameras.at(cam).at(t);
      o.state = ep.states[t];
      o.instruction = ep.instruction;
      const policy::PolicyBatch b = policy->make_batch({o});
      ASSERT_TRUE(b.aux_targets.defined()) << "episode " << i << " carries no targets";
      const torch::Tensor estimate = policy->estimate_aux(b);
      const torch::Tensor error = (estimate - b.aux_targets).abs().flatten().to(torch::kDouble);
      std::size_t k = 0;
      while (static_cast<int>(t) >= kEdges[k + 1]) ++k;
      sum_x[k] += error[0].item<double>();
      sum_y[k] += error[1].item<double>();
      ++frames[k];
    }
  }
  std::printf("| steps | frames | first target's error (cm, x / y) |\n|---|---|---|\n");
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (frames[k] == 0) continue;
    const bool last = k + 1 == frames.size();
    const std::string steps =
        last ? std::to_string(kEdges[k]) + "+"
             : std::to_string(kEdges[k]) + "-" + std::to_string(kEdges[k + 1] - 1);
    std::printf("| %s | %d | %.1f / %.1f |\n", steps.c_str(), frames[k], 100 * sum_x[k] / frames[k],
                100 * sum_y[k] / frames[k]);
  }
}

}  // namespace
}  // namespace vla::train
