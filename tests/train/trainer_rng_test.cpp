// A training run's randomness is its own: with the same seed it gives the same losses and
// weights, whatever the process does with libtorch's global generator meanwhile (other code
// calling torch::manual_seed or drawing from it between two steps).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <map>

#include "fixtures.h"
#include "vla/train/trainer.h"

namespace vla::train {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  std::vector<double> losses;  // every metrics record: training loss or validation loss
  std::map<std::string, torch::Tensor> weights;
};

// `disturb`: after every metrics record, reseed libtorch's global generator and draw from it.
Outcome train(const TrainConfig& config, const fs::path& out, bool disturb) {
  Outcome r;
  TrainOptions o;
  o.progress = false;
  o.on_metrics = [&](const MetricsRecord& m) {
    r.losses.push_back(std::isfinite(m.loss) ? m.loss : m.val_loss);
    if (disturb) {
      torch::manual_seed(7919 * r.losses.size());
      torch::randn({16});
    }
  };
  Trainer trainer(config, out, o);
  trainer.run();
  for (const auto& [name, t] : trainer.policy()->state_tensors()) r.weights[name] = t.clone();
  return r;
}

void expect_same(const Outcome& a, const Outcome& b) {
  EXPECT_EQ(a.losses, b.losses);
  ASSERT_EQ(a.weights.size(), b.weights.size());
  for (const auto& [name, t] : a.weights) {
    ASSERT_TRUE(b.weights.count(name)) << name;
    EXPECT_TRUE(torch::equal(t, b.weights.at(name))) << name << " differs";
  }
}

// Flow matching draws noise and times in every loss (and validation draws its own).
TEST(TrainerRng, FlowRunIsUnaffectedByTheGlobalTorchGenerator) {
  const fs::path dir = vla::testing::fresh_dir("rng_flow");
  testing::record_twist_episodes(dir / "episodes", 3);
  TrainConfig c = testing::tiny_config(
      "tiny_flow.yaml",
      {"data.path=" + (dir / "episodes").string(), "steps=6", "log_every=1", "eval_every=3"});
  torch::manual_seed(1);
  const Outcome a = train(c, dir / "a", false);
  torch::manual_seed(2);
  const Outcome b = train(c, dir / "b", true);
  ASSERT_EQ(a.losses.size(), 8u);  // 6 steps, 2 validations
  expect_same(a, b);
  // The comparison can fail: another seed gives other numbers.
  c.seed = 8;
  EXPECT_NE(train(c, dir / "c", false).losses, a.losses);
}

// LoRA dropout masks (and the adapters' initial values) come from the run's seed too.
TEST(TrainerRng, LoraDropoutIsUnaffectedByTheGlobalTorchGenerator) {
  const fs::path dir = vla::testing::fresh_dir("rng_lora");
  testing::record_frames(dir / "frames");
  const TrainConfig c = testing::tiny_config(
      "tiny_json.yaml",
      {"data.path=" + (dir / "frames").string(), "log_every=1", "stages[1].lora.dropout=0.3"});
  torch::manual_seed(1);
  const Outcome a = train(c, dir / "a", false);
  torch::manual_seed(2);
  const Outcome b = train(c, dir / "b", true);
  ASSERT_EQ(a.losses.size(), 10u);  // 8 steps, a validation at each stage end
  expect_same(a, b);
}

}  // namespace
}  // namespace vla::train
