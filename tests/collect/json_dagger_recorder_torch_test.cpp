// DAgger frames for JSON-command policies: every visited state is stored as a frame with the
// seed-001 rule's command for it, recording resumes, other settings and foreign datasets are
// refused, twist policies and bad options too.
#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"
#include "tests/support/tiny_policy.h"
#include "vla/collect/json_dagger_recorder.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/rng.h"
#include "vla/data/frame_dataset.h"
#include "vla/sim/registry.h"

namespace vla::collect {
namespace {

const sim::World& json_world() {
  return sim::find_world("nav");
}

JsonDaggerOptions small_json_options() {
  JsonDaggerOptions o;
  o.episodes = 2;
  o.seed = 5;
  o.max_steps = 4;
  o.env.image_width = 32;
  o.env.image_height = 32;
  o.policy_dir = "tiny";
  return o;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// With beta = 1 the expert drives, so the path can be replayed: each frame must be the camera
// image of that state and its label the expert's command there.
TEST(JsonDagger, EveryFrameIsTheStateSeenAndTheExpertsCommandForIt) {
  auto policy = testing::tiny_policy("json");
  const auto dir = testing::fresh_dir("json_dagger_replay");
  JsonDaggerOptions o = small_json_options();
  o.episodes = 1;
  o.beta = 1.0;
  EXPECT_EQ(record_json_dagger_frames(dir, json_world(), *policy, o), 1);

  const auto frames = data::read_frame_csv(dir / data::kFrameCsvName);
  ASSERT_GE(frames.size(), 1u);
  ASSERT_LE(frames.size(), 4u);  // max_steps commands
  const auto env = json_world().make_env(o.env);
  const auto expert = json_world().make_expert(sim::ActionInterface::kJsonCommand);
  sim::TaskSpec task;
  task.target = "ball";
  task.action_interface = sim::ActionInterface::kJsonCommand;
  task.max_steps = o.max_steps;
  Observation obs = env->reset(mix_seed(o.seed, 0), task);
  for (std::size_t t = 0; t < frames.size(); ++t) {
    const std::string label = expert->next(*env).text;
    EXPECT_NE(label.find("\"action\""), std::string::npos) << label;
    EXPECT_EQ(frames[t].output, label) << "step " << t;
    EXPECT_EQ(frames[t].instruction, env->task().instruction);
    EXPECT_EQ(frames[t].image_file_name, "dagger_00000_00" + std::to_string(t) + ".png");
    EXPECT_TRUE(read_png(dir / data::kFrameImageDir / frames[t].image_file_name) ==
                obs.images.at("front"))
        << "step " << t;
    obs = env->step(sim::Action::command(label)).observation;
  }
}

TEST(JsonDagger, ResumesAndRefusesOtherSettings) {
  auto policy = testing::tiny_policy("json");
  const auto dir = testing::fresh_dir("json_dagger_resume");
  JsonDaggerOptions o = small_json_options();
  int called = 0;
  o.on_episode = [&](int, const JsonDaggerEpisode& e) {
    ++called;
    EXPECT_FALSE(e.frames.empty());
  };
  EXPECT_EQ(record_json_dagger_frames(dir, json_world(), *policy, o), 2);
  EXPECT_EQ(called, 2);
  const auto first = data::read_frame_csv(dir / data::kFrameCsvName);
  ASSERT_GE(first.size(), 2u);
  EXPECT_EQ(first.front().image_file_name.rfind("dagger_00000_", 0), 0u);
  EXPECT_EQ(first.back().image_file_name.rfind("dagger_00001_", 0), 0u);

  // One more episode: only it runs, and the rows already written stay as they were.
  o.episodes = 3;
  called = 0;
  EXPECT_EQ(record_json_dagger_frames(dir, json_world(), *policy, o), 3);
  EXPECT_EQ(called, 1);
  const auto after = data::read_frame_csv(dir / data::kFrameCsvName);
  ASSERT_GT(after.size(), first.size());
  EXPECT_TRUE(std::equal(first.begin(), first.end(), after.begin()));
  EXPECT_EQ(after.back().image_file_name.rfind("dagger_00002_", 0), 0u);

  // A recording from before --dagger-max-move (no max_move_m in dagger.json) still resumes.
  auto stored = nlohmann::json::parse(read_file(dir / kJsonDaggerSettingsName));
  ASSERT_TRUE(stored.contains("max_move_m"));
  stored.erase("max_move_m");
  write_file_atomic(dir / kJsonDaggerSettingsName, stored.dump());
  EXPECT_EQ(record_json_dagger_frames(dir, json_world(), *policy, o), 3);

  // The same directory with another seed would mix two recordings: refused, naming the key.
  JsonDaggerOptions other = o;
  other.seed = 6;
  const std::string m =
      message_of([&] { record_json_dagger_frames(dir, json_world(), *policy, other); });
  EXPECT_NE(m.find("seed = 5"), std::string::npos) << m;
  EXPECT_EQ(data::read_frame_csv(dir / data::kFrameCsvName), after);  // nothing lost
}

TEST(JsonDagger, RefusesAForeignFrameDatasetTwistPoliciesAndBadOptions) {
  auto json = testing::tiny_policy("json");
  const auto foreign = testing::fresh_dir("json_dagger_foreign");
  data::write_frame_csv(foreign / data::kFrameCsvName,
                        {{"1.50_from_ball_1.png", "go to the ball", "{}"}});
  const std::string m = message_of(
      [&] { record_json_dagger_frames(foreign, json_world(), *json, small_json_options()); });
  EXPECT_NE(m.find("dagger.json"), std::string::npos) << m;

  const auto dir = testing::fresh_dir("json_dagger_bad");
  auto flow = testing::tiny_policy("flow");
  const std::string twist = message_of(
      [&] { record_json_dagger_frames(dir, json_world(), *flow, small_json_options()); });
  EXPECT_NE(twist.find("head json"), std::string::npos) << twist;
  EXPECT_FALSE(std::filesystem::exists(dir / kJsonDaggerSettingsName));  // refused up front

  JsonDaggerOptions bad = small_json_options();
  bad.beta = -0.1;
  const std::string beta =
      message_of([&] { record_json_dagger_frames(dir, json_world(), *json, bad); });
  EXPECT_NE(beta.find("beta"), std::string::npos) << beta;
  bad = small_json_options();
  bad.max_move_m = -0.5;
  const std::string move =
      message_of([&] { record_json_dagger_frames(dir, json_world(), *json, bad); });
  EXPECT_NE(move.find("max_move_m"), std::string::npos) << move;
}

}  // namespace
}  // namespace vla::collect
