// Executor with real threads: random chunk streams through the safety layer onto a recording
// robot, NaN chunks, inference failures and pauses (stale timeout), e-stop latching and late
// replies. Timing bounds are generous (a loaded 2-core machine); exact timing is covered on an
// injected clock in safety_test.
#include "vla/runtime/executor.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "test_robot.h"
#include "vla/runtime/sim_robot.h"

namespace vla::runtime {
namespace {

using testing::RecordingRobot;
using testing::ScriptedSource;
using testing::test_limits;
using testing::wait_for;

constexpr double kPeriod = 0.02;

struct Rig {
  std::shared_ptr<RecordingRobot> robot = std::make_shared<RecordingRobot>(test_limits(), kPeriod);
  std::shared_ptr<ScriptedSource> source;
  std::unique_ptr<Executor> executor;

  explicit Rig(int horizon = 8, double dt = 0.1, SchedulerConfig sched = SchedulerConfig{}) {
    source = std::make_shared<ScriptedSource>(horizon, 3, dt);
    executor = std::make_unique<Executor>(robot, source, ExecutorConfig{}, SafetyConfig{}, sched);
    executor->set_instruction("go to the red ball");
  }
};

TEST(Executor, RandomStreamsNeverExceedLimitsAtTheRobot) {
  for (const char* mode : {"ensemble", "crossfade", "none"}) {
    SchedulerConfig sched;
    sched.blend = mode;
    Rig rig(8, 0.1, sched);
    rig.source->nan_every_ = 5;
    rig.executor->start();
    ASSERT_TRUE(wait_for([&] { return rig.robot->applied().size() >= 40; }, 8.0)) << mode;
    rig.executor->stop();
    EXPECT_TRUE(rig.robot->violations().empty()) << mode << ": " << rig.robot->violations()[0];
    const ExecutorStatus st = rig.executor->status();
    EXPECT_FALSE(st.running);
    EXPECT_GT(st.chunks_accepted, 1) << mode;
    EXPECT_GT(rig.executor->safety().snapshot().counters.velocity_clamp +
                  rig.executor->safety().snapshot().counters.step_clamp,
              0);
  }
}

TEST(Executor, NanChunksNeverReachTheRobot) {
  Rig rig;
  rig.source->nan_every_ = 2;
  rig.source->inf_every_ = 3;
  rig.executor->start();
  ASSERT_TRUE(wait_for([&] { return rig.executor->status().chunks_rejected >= 3; }, 8.0));
  rig.executor->stop();
  for (const auto& a : rig.robot->applied()) {
    for (double x : a) ASSERT_TRUE(std::isfinite(x));
  }
  EXPECT_TRUE(rig.robot->violations().empty());
  EXPECT_GE(rig.executor->safety().snapshot().counters.non_finite, 3);
}

// Pausing inference (or inference dying) mid-chunk: the last chunk still has seconds of actions,
// but the robot must stop within the stale timeout (0.5 s) + one control period of it.
void expect_stop_after_inference_ends(Rig& rig, const std::function<void()>& end_inference) {
  rig.executor->start();
  ASSERT_TRUE(wait_for([&] { return rig.robot->applied().size() >= 20; }, 8.0));
  end_inference();
  // Let an in-flight request land, then note when the last chunk was produced.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto last_reply = rig.source->last_reply();
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  rig.executor->stop();
  const auto applies = rig.robot->apply_times();
  ASSERT_FALSE(applies.empty());
  const double last_apply_after_reply =
      std::chrono::duration<double>(applies.back() - last_reply).count();
  // Generous slack for a loaded machine; the exact bound is checked on an injected clock.
  EXPECT_LE(last_apply_after_reply, 0.5 + kPeriod + 0.35);
  bool stopped_after = false;
  for (const auto& t : rig.robot->stop_times()) stopped_after = stopped_after || t > applies.back();
  EXPECT_TRUE(stopped_after);
  const SafetySnapshot s = rig.executor->safety().snapshot();
  EXPECT_GE(s.counters.stale, 1);
}

TEST(Executor, PausedInferenceStopsTheRobotAfterTheStaleTimeout) {
  Rig rig(100, 0.1);  // 10 s chunks: only the timeout can stop it
  expect_stop_after_inference_ends(rig, [&] { rig.executor->set_inference_paused(true); });
  EXPECT_TRUE(rig.executor->status().inference_paused);
}

TEST(Executor, FailingInferenceIsCaughtAndStopsTheRobot) {
  Rig rig(100, 0.1);
  expect_stop_after_inference_ends(rig, [&] { rig.source->fail_after_ = rig.source->calls(); });
  const ExecutorStatus st = rig.executor->status();
  EXPECT_GT(st.inference_errors, 0);
  EXPECT_NE(st.last_error.find("scripted inference failure"), std::string::npos);
}

TEST(Executor, EstopLatchesUntilReset) {
  Rig rig;
  rig.executor->start();
  ASSERT_TRUE(wait_for([&] { return rig.robot->applied().size() >= 10; }, 8.0));
  rig.executor->safety().estop("test", rig.executor->now_s());
  const std::size_t applied_at_estop = rig.robot->applied().size();
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  // At most the tick that was already past its safety check may still land.
  EXPECT_LE(rig.robot->applied().size(), applied_at_estop + 1);
  EXPECT_TRUE(rig.executor->safety().latched());
  const std::size_t applied_latched = rig.robot->applied().size();
  rig.executor->safety().reset_estop(rig.executor->now_s());
  // A reset is not a start: the robot stays where it is until resume().
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_EQ(rig.robot->applied().size(), applied_latched);
  EXPECT_TRUE(rig.executor->safety().held());
  EXPECT_TRUE(rig.executor->safety().resume(rig.executor->now_s()));
  EXPECT_TRUE(wait_for([&] { return rig.robot->applied().size() > applied_latched + 5; }, 8.0));
  rig.executor->stop();
  EXPECT_TRUE(rig.robot->violations().empty());
}

TEST(Executor, LateRepliesAreDiscarded) {
  Rig rig;
  rig.source->fixed_sequence_ = 1;  // every reply claims to answer request 1
  rig.executor->start();
  ASSERT_TRUE(wait_for([&] { return rig.executor->status().replies_discarded >= 3; }, 8.0));
  rig.executor->stop();
  const ExecutorStatus st = rig.executor->status();
  EXPECT_EQ(st.chunks_accepted, 1);
  EXPECT_EQ(st.current_sequence, 1u);
}

TEST(Executor, CollisionFromTheRobotStopsIt) {
  Rig rig;
  rig.executor->start();
  ASSERT_TRUE(wait_for([&] { return rig.robot->applied().size() >= 10; }, 8.0));
  rig.robot->set_collision(true);
  ASSERT_TRUE(wait_for([&] { return rig.executor->safety().latched(); }, 8.0));
  const std::size_t n = rig.robot->applied().size();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  rig.executor->stop();
  EXPECT_EQ(rig.robot->applied().size(), n);
  EXPECT_EQ(rig.executor->safety().snapshot().counters.collision, 1);
}

// Faster than real time: the clock runs well ahead of the wall, every action still passes the
// limits, and the robot keeps being driven (no stale stops) because time passes at the wall's
// pace while inference runs. A robot that is not simulated refuses it.
TEST(Executor, FasterThanRealTimeRunsTheClockAheadOfTheWall) {
  Rig rig;
  EXPECT_THROW(rig.executor->set_faster_than_real_time(true), Error);
  rig.robot->simulated_ = true;
  rig.executor->set_faster_than_real_time(true);
  const double clock0 = rig.executor->now_s();
  const auto wall0 = std::chrono::steady_clock::now();
  rig.executor->start();
  ASSERT_TRUE(wait_for([&] { return rig.robot->applied().size() >= 500; }, 20.0));
  rig.executor->stop();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double clock = rig.executor->now_s() - clock0;
  EXPECT_GT(clock, 2.0 * wall) << "clock " << clock << " s in " << wall << " s of wall time";
  EXPECT_GE(clock, 500 * kPeriod * 0.99);
  EXPECT_TRUE(rig.robot->violations().empty()) << rig.robot->violations()[0];
  const ExecutorStatus st = rig.executor->status();
  EXPECT_TRUE(st.faster_than_real_time);
  EXPECT_GT(st.chunks_accepted, 10);
  // Stops only while waiting for the first chunk and the executor's own final braking.
  EXPECT_LT(rig.robot->stop_times().size(), 0.1 * rig.robot->applied().size());
  rig.executor->set_faster_than_real_time(false);
  EXPECT_FALSE(rig.executor->status().faster_than_real_time);
}

TEST(Executor, StartsAndStopsCleanly) {
  Rig rig;
  for (int i = 0; i < 3; ++i) {
    rig.executor->start();
    rig.executor->start();  // idempotent
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    rig.executor->stop();
    rig.executor->stop();
    EXPECT_FALSE(rig.executor->running());
  }
  EXPECT_THROW(rig.executor->set_instruction(std::string("\xff\xfe")), Error);
  EXPECT_THROW(rig.executor->set_instruction(""), Error);
  // Mismatched action width is refused up front.
  auto wide = std::make_shared<ScriptedSource>(4, 5, 0.1);
  EXPECT_THROW(Executor(rig.robot, wide), Error);
}

// A JSON-command source: always the same rotation.
class RotateSource : public ActionSource {
 public:
  ActionSourceInfo info() const override {
    ActionSourceInfo i;
    i.head = "json";
    i.horizon = 1;
    i.action_dim = 2;
    i.json_commands = true;
    return i;
  }
  ActionReply infer(const ActionRequest& r) override {
    ++calls;
    ActionReply reply;
    reply.sequence = r.sequence;
    reply.actions = {{0.0, 0.52}};
    reply.command_text = R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": false}})";
    return reply;
  }
  std::atomic<int> calls{0};
};

TEST(Executor, JsonCommandsRunOnTheSimRobotAndStopOnEstop) {
  SimRobotConfig cfg;
  cfg.image_width = cfg.image_height = 16;
  auto robot = std::make_shared<SimRobot>(cfg, 1, "ball");
  auto source = std::make_shared<RotateSource>();
  Executor ex(robot, source);
  ex.set_instruction("turn around");
  const double yaw0 = robot->status().state[2];
  ex.start();
  // One 30° turn takes about half a second of real time (paced at 50 Hz). Wait for the turn
  // itself, not for a call count: the next command may be requested before this one ends.
  auto turned = [&] {
    return std::abs(std::remainder(robot->status().state[2] - yaw0, 6.283185307179586));
  };
  ASSERT_TRUE(wait_for([&] { return turned() > 0.3; }, 10.0));
  ex.safety().estop("stop the test", ex.now_s());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double yaw_at_stop = robot->status().state[2];
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_NEAR(robot->status().state[2], yaw_at_stop, 0.05);  // no more turning once latched
  ex.stop();
  EXPECT_GT(std::abs(std::remainder(yaw_at_stop - yaw0, 6.283185307179586)), 0.3);
  const ExecutorStatus st = ex.status();
  EXPECT_TRUE(st.json_commands);
  EXPECT_NE(st.current_command.find("rotate"), std::string::npos);
  EXPECT_GT(st.control.ticks, 10);
}

// A source that caches its prefix: a fresh handle when the request carries none.
class LatentSource : public testing::ScriptedSource {
 public:
  LatentSource() : ScriptedSource(8, 3, 0.1) {}
  ActionReply infer(const ActionRequest& request) override {
    ActionReply reply = ScriptedSource::infer(request);
    std::lock_guard lock(mutex_);
    seen_.push_back(
        {request.cache_latent, request.latent != nullptr, request.observation.instruction});
    if (request.latent) {
      reply.latent = request.latent;
    } else {
      reply.latent = std::make_shared<const LatentHandle>();
      reply.latent_fresh = true;
    }
    return reply;
  }
  struct Seen {
    bool cache, held;
    std::string instruction;
  };
  std::vector<Seen> seen() const {
    std::lock_guard lock(mutex_);
    return seen_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Seen> seen_;
};

// executor.latent_every_steps: the source's prefix is sent back within the window and encoded
// afresh after it and at a new instruction; the status counts the reuses.
TEST(Executor, LatentCachingReusesThePrefixWithinTheWindowAndAfreshForANewInstruction) {
  auto robot = std::make_shared<testing::RecordingRobot>(testing::test_limits(), kPeriod);
  auto source = std::make_shared<LatentSource>();
  ExecutorConfig config;
  config.latent_every_steps = 40;  // 0.8 s at 50 Hz; chunks are asked for every 0.2 s
  Executor ex(robot, source, config);
  ex.set_instruction("go to the red ball");
  ex.start();
  ASSERT_TRUE(testing::wait_for([&] { return source->seen().size() >= 8; }, 10.0));
  ex.set_instruction("find the medical kit");
  const std::size_t switched = source->seen().size();
  ASSERT_TRUE(testing::wait_for([&] { return source->seen().size() >= switched + 4; }, 10.0));
  ex.stop();
  const auto seen = source->seen();
  int held = 0;
  for (const auto& s : seen) {
    EXPECT_TRUE(s.cache);
    held += s.held ? 1 : 0;
  }
  EXPECT_FALSE(seen.front().held);
  EXPECT_GT(held, static_cast<int>(seen.size()) / 2) << "the prefix was encoded at every request";
  EXPECT_LT(held, static_cast<int>(seen.size())) << "the window never ran out";
  for (const auto& s : seen) {
    if (s.instruction == "find the medical kit") {
      EXPECT_FALSE(s.held) << "a new instruction reused the old prefix";
      break;
    }
  }
  EXPECT_EQ(ex.status().latent_reuses, held);

  // Off (the default): no request asks for a handle.
  auto plain_source = std::make_shared<LatentSource>();
  Executor plain(robot, plain_source);
  plain.set_instruction("go to the red ball");
  plain.start();
  ASSERT_TRUE(testing::wait_for([&] { return plain_source->seen().size() >= 3; }, 10.0));
  plain.stop();
  for (const auto& s : plain_source->seen()) EXPECT_FALSE(s.cache || s.held);

  ExecutorConfig bad;
  bad.latent_every_steps = -1;
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace vla::runtime

namespace vla::runtime {
namespace {

// A source that thinks: a new answer when the request carries none, else acts on the one sent.
class ThinkingSource : public testing::ScriptedSource {
 public:
  ThinkingSource() : ScriptedSource(8, 3, 0.1) {}
  ActionReply infer(const ActionRequest& request) override {
    ActionReply reply = ScriptedSource::infer(request);
    std::lock_guard lock(mutex_);
    requests_.push_back({request.think, request.thought, request.observation.instruction});
    if (request.think && request.thought.empty()) {
      reply.thought = "answer " + std::to_string(++answers_);
      reply.thought_fresh = true;
    } else {
      reply.thought = request.thought;
    }
    return reply;
  }
  struct Seen {
    bool think;
    std::string thought, instruction;
  };
  std::vector<Seen> requests() const {
    std::lock_guard lock(mutex_);
    return requests_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Seen> requests_;
  int answers_ = 0;
};

// executor.think: the answer is cached and sent back with each request; reasoning re-runs every
// think_every_steps control ticks and at a new instruction; the status shows the answer.
TEST(Executor, ThinkingReasonsAtTheLowerRateAndAfreshForANewInstruction) {
  auto robot = std::make_shared<testing::RecordingRobot>(testing::test_limits(), kPeriod);
  auto source = std::make_shared<ThinkingSource>();
  ExecutorConfig config;
  config.think = true;
  config.think_every_steps = 40;  // 0.8 s at 50 Hz; chunks are asked for every 0.2 s
  Executor ex(robot, source, config);
  ex.set_instruction("go to the red ball");
  ex.start();
  ASSERT_TRUE(testing::wait_for([&] { return source->requests().size() >= 8; }, 10.0));
  ex.set_instruction("find the medical kit");
  const std::size_t switched = source->requests().size();
  ASSERT_TRUE(testing::wait_for([&] { return source->requests().size() >= switched + 4; }, 10.0));
  ex.stop();
  const auto seen = source->requests();
  int fresh = 0;
  std::string last;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_TRUE(seen[i].think);
    if (seen[i].thought.empty()) {
      ++fresh;
    } else {
      EXPECT_EQ(seen[i].thought, last) << "request " << i << " sent another answer than the newest";
    }
    if (seen[i].thought.empty()) last = "answer " + std::to_string(fresh);
  }
  EXPECT_TRUE(seen.front().thought.empty());
  EXPECT_LT(fresh, static_cast<int>(seen.size()) / 2) << "reasoning ran at the action rate";
  // The first request under the new instruction reasons again.
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (seen[i].instruction == "find the medical kit") {
      EXPECT_TRUE(seen[i].thought.empty()) << i;
      break;
    }
  }
  EXPECT_EQ(ex.status().thought.rfind("answer ", 0), 0u) << ex.status().thought;

  ExecutorConfig bad;
  bad.think_every_steps = 0;
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace vla::runtime
