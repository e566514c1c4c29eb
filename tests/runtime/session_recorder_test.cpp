// SessionRecorder (runtime/session_recorder.h): start → samples → keep writes an episode that
// data::EpisodeReader reads back with the typed instruction and exactly the actions that reached
// the robot; discard writes nothing; a kept episode survives a later discard; the robot ending
// or resetting the episode stops the capture. First on hand-made ticks (exact), then over a real
// Session driving the nav SimRobot from a TeleopSource (real threads, safety layer in the loop).
#include "vla/runtime/session_recorder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>

#include "test_robot.h"
#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/data/episode_dataset.h"
#include "vla/runtime/session.h"
#include "vla/runtime/teleop_source.h"

namespace vla::runtime {
namespace {

RecorderSpec twist_spec(const std::string& name) {
  RecorderSpec spec;
  spec.dir = vla::testing::fresh_path(name);
  spec.env_args = {{"env_name", "nav"}};
  spec.action_interface = "twist";
  spec.action_dim = 2;
  return spec;
}

TickRecord tick(double t, int steps, std::vector<double> action) {
  TickRecord r;
  r.time_s = t;
  r.robot.time_s = t;
  r.robot.steps = steps;
  r.robot.state = {0.1 * steps, 0.0, 0.0, 0.0, 0.0};
  r.action = std::move(action);
  r.stopped = r.action.empty();
  return r;
}

// Frames change every other tick; the recorder stores the new ones only.
SessionRecorder::FrameSource frames(int& calls) {
  return [&calls](std::uint64_t* id) -> std::optional<Image> {
    ++calls;
    *id = 1 + static_cast<std::uint64_t>(calls / 2);
    Image img(4, 4, 3);
    std::fill(img.pixels.begin(), img.pixels.end(), static_cast<std::uint8_t>(*id));
    return img;
  };
}

TEST(SessionRecorder, KeepWritesTheTicksActionsAndInstruction) {
  SessionRecorder rec(twist_spec("recorder_keep"));
  int calls = 0;
  rec.on_tick(tick(0.0, 0, {0.3, 0.0}), frames(calls));  // not recording: ignored
  EXPECT_EQ(calls, 0);
  EXPECT_THROW(rec.keep(), Error);  // nothing to keep
  rec.start("drive to the red ball", 5, "ball");
  EXPECT_THROW(rec.start("again", 5, "ball"), Error);
  for (int k = 1; k <= 8; ++k) rec.on_tick(tick(0.02 * k, k, {0.05 * k, -0.1}), frames(calls));
  rec.on_tick(tick(0.18, 9, {}), frames(calls));  // stopped by the safety layer: zeros
  RecorderStatus st = rec.status();
  EXPECT_EQ(st.state, RecorderState::kRecording);
  EXPECT_EQ(st.samples, 9);
  EXPECT_NEAR(st.rate_hz, 50.0, 1e-6);
  EXPECT_EQ(st.frames, 5);  // ids 1,2,2,3,3,4,4,5,5
  rec.stop();
  rec.on_tick(tick(0.20, 10, {0.4, 0.0}), frames(calls));  // stopped: ignored
  EXPECT_THROW(rec.start("another", 5, "ball"), Error);    // keep or discard first
  EXPECT_EQ(rec.keep(), 0);
  st = rec.status();
  EXPECT_EQ(st.state, RecorderState::kIdle);
  EXPECT_EQ(st.episodes_kept, 1);
  EXPECT_EQ(st.last_kept_samples, 9);
  EXPECT_EQ(st.dataset_episodes, 1);

  data::EpisodeReader reader(rec.status().dir);
  ASSERT_EQ(reader.size(), 1);
  const data::Episode e = reader.read(0);
  EXPECT_EQ(e.instruction, "drive to the red ball");
  EXPECT_EQ(e.seed, 5u);
  EXPECT_EQ(e.target, "ball");
  EXPECT_EQ(e.action_interface, "twist");
  ASSERT_EQ(e.num_samples(), 9u);
  for (int k = 1; k <= 8; ++k) {
    EXPECT_DOUBLE_EQ(e.actions[k - 1][0], 0.05 * k);
    EXPECT_DOUBLE_EQ(e.actions[k - 1][1], -0.1);
    EXPECT_DOUBLE_EQ(e.states[k - 1][0], 0.1 * k);
  }
  EXPECT_EQ(e.actions[8], (std::vector<double>{0.0, 0.0}));
  ASSERT_EQ(e.front.size(), 9u);  // every sample has a frame; repeats fill the gaps
  EXPECT_EQ(e.front[0].pixels[0], 1);
  EXPECT_EQ(e.front[2].pixels[0], 2);
  EXPECT_EQ(e.dones.back(), 1);
}

TEST(SessionRecorder, DiscardWritesNothingAndKeepsEarlierEpisodes) {
  SessionRecorder rec(twist_spec("recorder_discard"));
  int calls = 0;
  rec.start("first", 1, "medkit");
  for (int k = 1; k <= 5; ++k) rec.on_tick(tick(0.02 * k, k, {0.1, 0.0}), frames(calls));
  ASSERT_EQ(rec.keep(), 0);
  rec.start("second", 1, "medkit");
  for (int k = 6; k <= 20; ++k) rec.on_tick(tick(0.02 * k, k, {0.2, 0.0}), frames(calls));
  rec.discard();
  EXPECT_EQ(rec.status().state, RecorderState::kIdle);
  EXPECT_EQ(rec.status().samples, 0);
  rec.discard();  // idle: a no-op
  data::EpisodeReader reader(rec.status().dir);
  ASSERT_EQ(reader.size(), 1);
  const data::Episode e = reader.read(0);
  EXPECT_EQ(e.instruction, "first");
  EXPECT_EQ(e.num_samples(), 5u);
  // A discarded recording leaves the recorder ready for the next one.
  rec.start("third", 1, "medkit");
  rec.on_tick(tick(0.5, 21, {0.1, 0.0}), frames(calls));
  EXPECT_EQ(rec.keep(), 1);
  EXPECT_EQ(data::EpisodeReader(rec.status().dir).size(), 2);
}

TEST(SessionRecorder, TheRobotEndingOrResettingTheEpisodeStopsTheCapture) {
  SessionRecorder rec(twist_spec("recorder_end"));
  int calls = 0;
  rec.start("go", 0, "ball");
  rec.on_tick(tick(0.02, 10, {0.1, 0.0}), frames(calls));
  rec.on_tick(tick(0.04, 3, {0.1, 0.0}), frames(calls));  // steps went back: a reset
  EXPECT_EQ(rec.status().state, RecorderState::kStopped);
  EXPECT_EQ(rec.status().samples, 1);
  rec.discard();

  rec.start("go", 0, "ball");
  TickRecord done = tick(0.06, 4, {});
  done.robot.episode_done = done.robot.success = true;
  rec.on_tick(tick(0.04, 3, {0.1, 0.0}), frames(calls));
  rec.on_tick(done, frames(calls));
  rec.on_tick(tick(0.08, 5, {0.1, 0.0}), frames(calls));  // after the end: not recorded
  const RecorderStatus st = rec.status();
  EXPECT_EQ(st.state, RecorderState::kStopped);
  EXPECT_TRUE(st.success);
  EXPECT_EQ(st.samples, 2);
  ASSERT_EQ(rec.keep(), 0);
  const data::Episode e = data::EpisodeReader(rec.status().dir).read(0);
  EXPECT_TRUE(e.success);
  EXPECT_EQ(e.rewards.back(), 1.0);
}

TEST(SessionRecorder, PositionRobotsHoldTheLastActionWhileStopped) {
  RecorderSpec spec = twist_spec("recorder_position");
  spec.action_interface = "joint_position";
  spec.position_actions = true;
  SessionRecorder rec(spec);
  rec.start("hold", 0, "");
  rec.on_tick(tick(0.02, 1, {0.5, 0.7}), {});
  rec.on_tick(tick(0.04, 2, {}), {});
  ASSERT_EQ(rec.keep(), 0);
  const data::Episode e = data::EpisodeReader(rec.status().dir).read(0);
  ASSERT_EQ(e.num_samples(), 2u);
  EXPECT_EQ(e.actions[1], (std::vector<double>{0.5, 0.7}));
}

// The whole loop: a TeleopSource drives the nav SimRobot through the Session's executor and
// safety layer; the recorder attached to the session logs exactly what reached the robot.
TEST(SessionRecorder, RecordsATeleopSessionAfterSafety) {
  RuntimeConfig cfg;
  cfg.world = "nav";
  cfg.target = "ball";
  cfg.seed = 2;
  cfg.frame_hz = 20;
  cfg.robot.image_width = 32;
  cfg.robot.image_height = 32;
  cfg.scheduler.blend = "none";
  cfg.executor.refresh_interval_s = 0.04;
  TeleopConfig tc;
  tc.deadman_s = 5.0;  // the test's thread may be slow; the dead man has its own test
  auto teleop = std::make_shared<TeleopSource>(cfg.sim_world(), tc);
  auto session = make_sim_session(cfg, teleop);
  RecorderSpec spec = twist_spec("recorder_session");
  auto recorder = std::make_shared<SessionRecorder>(spec);
  attach_recorder(*session, recorder);
  std::mutex applied_mutex;
  std::vector<std::vector<double>> applied;  // every tick's action, from a second listener
  session->add_tick_listener([&](const TickRecord& t) {
    std::lock_guard lock(applied_mutex);
    applied.push_back(t.action.empty() ? std::vector<double>{0.0, 0.0} : t.action);
  });

  teleop->command({0.5, 0.0});
  recorder->start("drive forward", 2, "ball");  // before the first tick: the ramp is recorded
  session->set_instruction("drive forward");
  ASSERT_TRUE(testing::wait_for([&] { return recorder->status().samples >= 60; }, 20.0));
  const int index = recorder->keep();
  session.reset();  // stops the threads: `applied` is final
  ASSERT_EQ(index, 0);

  const data::Episode e = data::EpisodeReader(spec.dir).read(0);
  EXPECT_EQ(e.instruction, "drive forward");
  ASSERT_GE(e.num_samples(), 60u);
  ASSERT_EQ(e.front.size(), e.num_samples());  // the camera came along
  // The recorded actions are a contiguous run of what the robot got, in order.
  std::lock_guard lock(applied_mutex);
  const auto at = std::search(applied.begin(), applied.end(), e.actions.begin(), e.actions.end());
  EXPECT_NE(at, applied.end()) << "recorded actions are not what reached the robot";
  // After safety: the speed ramps up under the acceleration limit rather than jumping to 0.5,
  // and never exceeds the command.
  EXPECT_LT(e.actions.front()[0], 0.5);
  double top = 0.0;
  for (const auto& a : e.actions) top = std::max(top, a[0]);
  EXPECT_LE(top, 0.5 + 1e-9);
  EXPECT_GT(top, 0.3);
}

}  // namespace
}  // namespace vla::runtime
