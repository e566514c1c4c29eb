// Session over a recording robot and a scripted source (real threads): an e-stop reset never
// restarts motion by itself — no action reaches the robot and its steps stay put until start()
// or a new instruction — and the status reports per-episode safety with episode-relative times.
#include "vla/runtime/session.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "test_robot.h"
#include "vla/core/error.h"

namespace vla::runtime {
namespace {

using testing::RecordingRobot;
using testing::ScriptedSource;
using testing::test_limits;
using testing::wait_for;

constexpr double kSessionPeriod = 0.02;

struct SessionRig {
  std::shared_ptr<RecordingRobot> robot =
      std::make_shared<RecordingRobot>(test_limits(), kSessionPeriod);
  std::shared_ptr<ScriptedSource> source = std::make_shared<ScriptedSource>(8, 3, 0.1);
  std::unique_ptr<Session> session;

  SessionRig() {
    RuntimeConfig cfg;
    cfg.frame_hz = 10;
    session = std::make_unique<Session>(cfg, robot, source);
  }
  std::size_t applied() const { return robot->applied().size(); }
};

void sleep_s(double s) {
  std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

TEST(Session, ResetKeepsTheRobotStoppedUntilStart) {
  SessionRig rig;
  Session& s = *rig.session;
  EXPECT_THROW(s.start(), Error);  // no instruction yet
  s.set_instruction("go to the red ball");
  ASSERT_TRUE(wait_for([&] { return rig.applied() >= 20; }, 8.0));
  s.estop("test");
  EXPECT_EQ(s.status().state, SessionState::kEstopped);
  EXPECT_THROW(s.start(), Error);  // latched: reset first
  sleep_s(0.1);                    // a tick already past its safety check may land
  const std::size_t at_reset = rig.applied();
  const int steps_at_reset = s.status().steps;

  s.reset_estop();
  SessionStatus st = s.status();
  EXPECT_EQ(st.state, SessionState::kHeld);
  EXPECT_FALSE(st.safety.latched);
  EXPECT_TRUE(st.safety.held);
  const std::int64_t ticks_at_reset = st.executor.control_ticks;
  // Chunks keep their schedule while held, yet nothing but stop reaches the robot.
  sleep_s(1.5);
  st = s.status();
  EXPECT_EQ(rig.applied(), at_reset);
  EXPECT_EQ(st.steps, steps_at_reset);
  EXPECT_EQ(st.state, SessionState::kHeld);
  EXPECT_GT(st.executor.control_ticks, ticks_at_reset + 20);  // the loop runs, braking
  EXPECT_TRUE(st.executor.stopped);
  EXPECT_NE(st.executor.stop_reason.find("until the operator starts"), std::string::npos)
      << st.executor.stop_reason;
  EXPECT_EQ(to_json(st)["state"], "held");
  EXPECT_EQ(to_json(st)["safety"]["state"], "held");

  s.start();
  ASSERT_TRUE(wait_for([&] { return rig.applied() > at_reset + 10; }, 8.0));
  EXPECT_GT(s.status().steps, steps_at_reset);
  EXPECT_EQ(s.status().state, SessionState::kRunning);
  EXPECT_TRUE(rig.robot->violations().empty()) << rig.robot->violations().front();
}

TEST(Session, NewInstructionStartsAfterAReset) {
  SessionRig rig;
  Session& s = *rig.session;
  s.set_instruction("go to the red ball");
  ASSERT_TRUE(wait_for([&] { return rig.applied() >= 10; }, 8.0));
  s.estop("");
  sleep_s(0.1);
  s.reset_estop();
  const std::size_t at_reset = rig.applied();
  sleep_s(0.5);
  EXPECT_EQ(rig.applied(), at_reset);
  s.set_instruction("go to the blue box");  // Send is a start
  ASSERT_TRUE(wait_for([&] { return rig.applied() > at_reset + 10; }, 8.0));
  EXPECT_EQ(s.status().state, SessionState::kRunning);
}

TEST(Session, SafetyStatusIsPerEpisodeWithEpisodeTimes) {
  SessionRig rig;
  Session& s = *rig.session;
  s.set_instruction("go to the red ball");
  // The scripted chunks (±5 per dimension) push every limit: clamps at nearly every tick.
  ASSERT_TRUE(wait_for([&] { return rig.applied() >= 30; }, 8.0));
  s.estop("operator");
  nlohmann::json j = to_json(s.status());
  const nlohmann::json& safety = j["safety"];
  EXPECT_EQ(safety["state"], "latched");
  ASSERT_EQ(safety["pinned"].size(), 1u) << safety.dump();
  EXPECT_EQ(safety["pinned"][0]["kind"], "estop");
  const double estop_s = safety["pinned"][0]["time_s"].get<double>();
  EXPECT_GE(estop_s, 0.0);
  EXPECT_LE(estop_s, j["episode_time_s"].get<double>());
  EXPECT_EQ(safety["counters"]["estop"], 1);
  ASSERT_FALSE(safety["groups"].empty());
  for (const auto& g : safety["groups"]) {
    EXPECT_GE(g["first_s"].get<double>(), 0.0);
    EXPECT_LE(g["first_s"].get<double>(), g["last_s"].get<double>());
  }

  s.new_episode(1);
  j = to_json(s.status());
  EXPECT_EQ(j["safety"]["counters"]["total"], 0);
  EXPECT_TRUE(j["safety"]["pinned"].empty());
  EXPECT_TRUE(j["safety"]["groups"].empty());
  EXPECT_TRUE(j["safety"]["recent"].empty());
  EXPECT_EQ(j["safety"]["session_counters"]["estop"], 1);
  EXPECT_LT(j["episode_time_s"].get<double>(), 1.0);
  EXPECT_EQ(j["state"], "estopped");  // a new episode keeps the latch
  EXPECT_TRUE(j["safety"]["latched"].get<bool>());
}

// An episode that ends at another object than its target (a free-text instruction named
// another one) is reported as such, in the status and in the history, never as a bare failure.
TEST(Session, AnEpisodeEndingAtAnotherObjectSaysWhichOne) {
  SessionRig rig;
  Session& s = *rig.session;
  s.set_instruction("go to the ball");
  ASSERT_TRUE(wait_for([&] { return rig.applied() >= 5; }, 5.0));
  rig.robot->end_at("ball");
  ASSERT_TRUE(wait_for([&] { return s.status().state == SessionState::kDone; }, 5.0));
  const nlohmann::json j = to_json(s.status());
  EXPECT_EQ(j["outcome"], "wrong_target");
  EXPECT_EQ(j["robot"]["reached"], "ball");
  ASSERT_TRUE(wait_for([&] { return !s.episodes().empty(); }, 5.0));
  const EpisodeRecord r = s.episodes().back();
  EXPECT_EQ(r.outcome, "wrong_target");
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.reason.find("ball"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("medkit"), std::string::npos) << r.reason;
}

// Faster than real time is for simulated robots only; the status says whether it is on.
TEST(Session, FasterThanRealTimeOnlyForSimulatedRobots) {
  SessionRig rig;
  EXPECT_THROW(rig.session->set_faster_than_real_time(true), Error);
  EXPECT_FALSE(to_json(rig.session->status())["simulated"].get<bool>());
  rig.robot->simulated_ = true;
  rig.session->set_faster_than_real_time(true);
  const nlohmann::json j = to_json(rig.session->status());
  EXPECT_TRUE(j["simulated"].get<bool>());
  EXPECT_TRUE(j["executor"]["faster_than_real_time"].get<bool>());
}

}  // namespace
}  // namespace vla::runtime
