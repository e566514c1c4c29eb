// Shared helpers of the trainer tests: tiny datasets recorded with the real recorders (16×16
// images, a few frames / short episodes) so each test stays fast. Per-test directories come from
// tests/support/temp_dir.h (fresh_dir).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "tests/support/temp_dir.h"
#include "vla/collect/episode_recorder.h"
#include "vla/collect/frame_recorder.h"
#include "vla/collect/qa_recorder.h"
#include "vla/core/error.h"
#include "vla/sim/registry.h"
#include "vla/train/train_config.h"

namespace vla::train::testing {

// The message of the vla::Error `f` throws, or "<no error>".
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

inline std::filesystem::path data_file(const std::string& name) {
  return std::filesystem::path(VLA_TEST_DATA_DIR) / "train" / name;
}

inline sim::EnvOptions tiny_env() {
  sim::EnvOptions env;
  env.image_width = 16;
  env.image_height = 16;
  env.max_steps = 40;  // short twist episodes: the tests need steps, not successes
  return env;
}

inline const sim::World& nav() {
  return sim::find_world("nav");
}

// `n` twist episodes (state 5-D, actions [v, ω]).
inline std::filesystem::path record_twist_episodes(const std::filesystem::path& dir, int n = 5) {
  collect::EpisodeRecorderOptions o;
  o.episodes = n;
  o.seed = 11;
  o.action_interface = sim::ActionInterface::kTwist;
  o.env = tiny_env();
  collect::record_episodes(dir, nav(), o);
  return dir;
}

// `n` short tabletop pick_place episodes (state 7-D, actions 7-D joint targets) with both of the
// world's cameras, obs/front and obs/overhead, 16×16.
inline std::filesystem::path record_tabletop_episodes(const std::filesystem::path& dir, int n = 2) {
  collect::EpisodeRecorderOptions o;
  o.episodes = n;
  o.seed = 4;
  o.targets = {"pick_place"};
  o.env = tiny_env();
  o.env.max_steps = 12;  // 1.2 s at 10 Hz: steps to train on, not a finished task
  o.env.physics_hz = 250;
  collect::record_episodes(dir, sim::find_world("tabletop"), o);
  return dir;
}

// A seed-001 frame set: 7 frames per target (Table 4.1 proportions), two targets.
inline std::filesystem::path record_frames(const std::filesystem::path& dir) {
  collect::FrameRecorderOptions o;
  o.targets = {"ball", "medkit"};
  o.frames = 14;  // Table 4.1 proportions
  o.seed = 5;
  o.env = tiny_env();
  collect::record_frame_dataset(dir, nav(), o);
  return dir;
}

// A scene QA set: 6 scenes × 3 questions.
inline std::filesystem::path record_qa(const std::filesystem::path& dir) {
  collect::QaRecorderOptions o;
  o.examples = 18;
  o.questions_per_image = 3;
  o.seed = 2;
  o.env = tiny_env();
  collect::record_qa_dataset(dir, nav(), o);
  return dir;
}

inline TrainConfig tiny_config(const std::string& file, std::vector<std::string> overrides) {
  return load_train_config(data_file(file).string(), overrides);
}

}  // namespace vla::train::testing
