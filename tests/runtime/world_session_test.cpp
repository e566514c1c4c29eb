// What `vla serve --task <world>` runs, for worlds other than nav: a Session over the world's
// SimRobot (make_sim_session, chosen by RuntimeConfig::world alone) streams camera frames,
// steps the robot under the executor and the safety layer, and serves the world's scene.
#include <gtest/gtest.h>

#include "test_robot.h"
#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/data/episode_dataset.h"
#include "vla/runtime/session.h"

namespace vla::runtime {
namespace {

using testing::ScriptedSource;
using testing::wait_for;

RuntimeConfig world_config(const std::string& world, const std::string& target) {
  RuntimeConfig c;
  c.world = world;
  c.target = target;
  c.seed = 4;
  c.frame_hz = 20;
  c.robot.image_width = 32;
  c.robot.image_height = 32;
  return c;
}

TEST(WorldSession, ProbeWorldServesItsSceneFramesAndSteps) {
  auto source = std::make_shared<ScriptedSource>(8, 2, 0.1, 0.05);
  auto session = make_sim_session(world_config("probe", "right"), source);
  EXPECT_EQ(session->scene()["world"], "probe");
  EXPECT_EQ(session->scene()["target"], "right");
  session->set_instruction("go right");
  ASSERT_TRUE(wait_for([&] { return session->status().steps >= 10; }, 20.0))
      << to_json(session->status()).dump();
  std::uint64_t frame_id = 0;
  ASSERT_TRUE(wait_for([&] { return session->latest_frame(&frame_id).has_value(); }, 5.0));
  EXPECT_EQ(session->latest_frame()->width, 32);
  session->new_episode(5, "left");
  EXPECT_EQ(session->scene()["target"], "left");
  EXPECT_THROW(session->new_episode(5, "medkit"), Error);  // a nav target, not the probe's
}

TEST(WorldSession, TabletopArmServesBothCamerasAndTheArmInItsScene) {
  auto source = std::make_shared<ScriptedSource>(8, 7, 0.1, 0.05);
  RuntimeConfig config = world_config("tabletop", "");
  config.episode_log_dir = vla::testing::fresh_path("world_session_tabletop_log").string();
  auto session = make_sim_session(config, source);
  EXPECT_EQ(session->scene()["world"], "tabletop");
  EXPECT_GE(session->scene()["links"].size(), 3u);
  const Observation obs = session->robot()->observe();
  EXPECT_TRUE(obs.images.count("overhead"));
  EXPECT_TRUE(obs.images.count("front"));
  session->set_instruction("put the red cube in the bin");
  ASSERT_TRUE(wait_for([&] { return session->status().steps >= 10; }, 30.0))
      << to_json(session->status()).dump();
  ASSERT_TRUE(wait_for([&] { return session->latest_frame().has_value(); }, 5.0));
  // The logged episode names the arm's interface (joint targets), not the nav base's twist.
  session->new_episode(5);
  const data::Episode logged = data::EpisodeReader(config.episode_log_dir).read(0);
  EXPECT_EQ(logged.action_interface, "joint_position");
  EXPECT_EQ(logged.actions.front().size(), 7u);
  RuntimeConfig bad = world_config("moon", "");
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace vla::runtime
