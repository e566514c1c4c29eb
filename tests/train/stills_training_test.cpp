// Data kind `stills` (a still-frame set, `vla record --stills`): only the camera tokens' readout
// of the privileged targets trains on it, so a stills-only stage moves the vision side and the
// readout and leaves every action-side tensor bit-identical; a recipe without
// policy.aux_state_dims, or stills without the targets, is refused naming what is missing.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "fixtures.h"
#include "vla/core/safetensors_torch.h"
#include "vla/train/trainer.h"

namespace vla::train {
namespace {

namespace fs = std::filesystem;
using testing::error_of;
using testing::tiny_config;
using vla::testing::fresh_dir;

// Tiny one-object tabletop stills with the privileged targets (7 arm values + 8).
fs::path record_stills(const fs::path& dir, bool privileged) {
  collect::EpisodeRecorderOptions o;
  o.episodes = 4;
  o.stills = 3;
  o.seed = 9;
  o.targets = {"pick_place"};
  o.env = testing::tiny_env();
  o.env.max_steps = 30;
  o.env.physics_hz = 250;
  o.env.settings["graspables"] = 1;
  if (privileged) o.env.settings["privileged_state"] = 1;
  collect::record_episodes(dir, sim::find_world("tabletop"), o);
  return dir;
}

std::vector<std::string> stills_recipe(const fs::path& stills) {
  return {"data.kind=stills",
          "data.path=" + stills.string(),
          "data.test_fraction=0.25",
          "policy.state_dim=7",
          "policy.action_dim=7",
          "policy.aux_state_dims=8",
          "steps=4",
          "eval_every=4",
          "checkpoint_every=1",
          "keep_checkpoints=10"};
}

bool vision_side(const std::string& name) {
  for (const char* prefix : {"vision.", "projector.", "camera_embed", "aux_queries", "aux_head."}) {
    if (name.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

TEST(StillsTraining, OnlyTheVisionSideAndTheReadoutLearn) {
  const fs::path dir = fresh_dir("stills_training");
  const fs::path stills = record_stills(dir / "stills", /*privileged=*/true);
  TrainOptions quiet;
  quiet.progress = false;
  const TrainSummary s =
      Trainer(tiny_config("tiny_flow.yaml", stills_recipe(stills)), dir / "run", quiet).run();
  EXPECT_EQ(s.steps, 4);
  EXPECT_TRUE(std::isfinite(s.last_loss));
  const fs::path ck = dir / "run" / "checkpoints";
  auto first = safetensors::load(ck / "step_000001" / "model.safetensors");
  auto last = safetensors::load(ck / "step_000004" / "model.safetensors");
  int moved = 0, still = 0;
  for (const auto& [name, t] : first) {
    if (name.find("normalizer") != std::string::npos) continue;  // fitted buffers, not trained
    ASSERT_TRUE(last.count(name)) << name;
    const bool same = torch::equal(t, last.at(name));
    if (vision_side(name)) {
      moved += same ? 0 : 1;
    } else {
      EXPECT_TRUE(same) << name << " trained on stills, which have no action target";
      ++still;
    }
  }
  EXPECT_GT(moved, 4);
  EXPECT_GT(still, 10);  // the head, backbone and state projection were there to stay put

  // The validation line gives the readout's error per target, in metres for the positions.
  std::ifstream metrics(dir / "run" / "metrics.jsonl");
  std::string line;
  std::vector<double> error;
  while (std::getline(metrics, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("val_aux_error")) error = j.at("val_aux_error").get<std::vector<double>>();
  }
  ASSERT_EQ(error.size(), 8u);
  for (double e : error) {
    EXPECT_TRUE(std::isfinite(e));
    EXPECT_GE(e, 0.0);
  }
  // An untrained readout is off by table-scale distances, not by nothing or by kilometres.
  EXPECT_GT(error[0] + error[1], 1e-4);
  EXPECT_LT(error[0] + error[1], 2.0);
}

TEST(StillsTraining, RefusedWithoutAuxiliaryTargets) {
  const fs::path dir = fresh_dir("stills_refused");
  const fs::path plain = record_stills(dir / "plain", /*privileged=*/false);
  std::vector<std::string> no_aux = stills_recipe(plain);
  no_aux[5] = "policy.aux_state_dims=0";
  const std::string config = error_of([&] { tiny_config("tiny_flow.yaml", no_aux); });
  EXPECT_NE(config.find("aux_state_dims"), std::string::npos) << config;
  EXPECT_NE(config.find("stills"), std::string::npos) << config;
  // Stills recorded without the privileged state hold 7 values where 7 + 8 are asked for.
  TrainOptions quiet;
  quiet.progress = false;
  const std::string data = error_of([&] {
    Trainer(tiny_config("tiny_flow.yaml", stills_recipe(plain)), dir / "run", quiet).run();
  });
  EXPECT_NE(data.find("aux_state_dims 8"), std::string::npos) << data;
  EXPECT_NE(data.find("have 7 values"), std::string::npos) << data;
}

}  // namespace
}  // namespace vla::train
