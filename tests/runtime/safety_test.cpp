// SafetyLayer: limits under randomized streams, NaN rejection, the stale timeout, latches and
// command checks — all on an injected clock, so timing is exact.
#include "vla/runtime/safety.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_robot.h"

namespace vla::runtime {
namespace {

using testing::RecordingRobot;
using testing::test_limits;

constexpr double kSafetyPeriod = 0.02;

std::vector<std::vector<double>> chunk_of(std::vector<double> row, int h = 4) {
  return std::vector<std::vector<double>>(h, row);
}

TEST(Safety, RandomizedStreamsNeverExceedLimitsAtTheRobot) {
  RecordingRobot robot(test_limits(), kSafetyPeriod);
  SafetyLayer safety(test_limits(), kSafetyPeriod);
  safety.restart(robot.hold_action(), 0.0);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wild(-10.0, 10.0), unit(0.0, 1.0);
  int applied = 0;
  double t = 0.0;
  for (int k = 0; k < 20000; ++k) {
    t += kSafetyPeriod;
    if (k % 10 == 0) safety.admit_chunk(chunk_of({0.0, 0.0, 0.0}), t);  // keep it fresh
    std::vector<double> desired = {wild(rng), wild(rng), wild(rng)};
    // Now and then: NaN/Inf, or a value held at a bound, or a smooth stretch.
    const double r = unit(rng);
    if (r < 0.02) desired[k % 3] = std::nan("");
    if (r > 0.98) desired[(k + 1) % 3] = -INFINITY;
    if (r > 0.5 && r < 0.6) desired = {1.0, 2.0, 0.5};
    const SafetyDecision d = safety.filter(desired, robot.status(), t);
    if (d.stop) {
      robot.stop();
    } else {
      robot.apply(d.action);
      ++applied;
    }
  }
  EXPECT_TRUE(robot.violations().empty()) << robot.violations().front();
  EXPECT_GT(applied, 19000);
  const SafetyCounters c = safety.snapshot().counters;
  EXPECT_GT(c.non_finite, 0);
  EXPECT_GT(c.velocity_clamp, 0);
  EXPECT_GT(c.step_clamp, 0);
  EXPECT_GT(c.acceleration_clamp, 0);
  EXPECT_GT(c.position_clamp, 0);
}

TEST(Safety, ClampsMatchHandComputedValues) {
  ActionLimits l;
  l.min = {-1.0};
  l.max = {1.0};
  l.max_velocity = {1.1};       // 0.022 per tick
  l.max_acceleration = {10.0};  // 0.004 per tick²
  l.max_step = {kUnlimited};
  SafetyLayer safety(l, kSafetyPeriod);
  safety.restart({0.0}, 0.0);
  safety.admit_chunk(chunk_of({1.0}), 0.0);
  const RobotStatus st;
  EXPECT_NEAR(safety.filter(std::vector<double>{1.0}, st, 0.02).action[0], 0.004, 1e-12);
  EXPECT_NEAR(safety.filter(std::vector<double>{1.0}, st, 0.04).action[0], 0.012, 1e-12);
  EXPECT_NEAR(safety.filter(std::vector<double>{1.0}, st, 0.06).action[0], 0.024, 1e-12);
  EXPECT_NEAR(safety.filter(std::vector<double>{1.0}, st, 0.08).action[0], 0.040, 1e-12);
  EXPECT_NEAR(safety.filter(std::vector<double>{1.0}, st, 0.10).action[0], 0.060, 1e-12);
  EXPECT_EQ(safety.snapshot().counters.velocity_clamp, 0);
  // 0.060 + 0.020 + 0.004 = 0.084, but the velocity limit allows only +0.022 per tick.
  EXPECT_NEAR(safety.filter(std::vector<double>{1.0}, st, 0.12).action[0], 0.082, 1e-12);
  const SafetyCounters c = safety.snapshot().counters;
  EXPECT_EQ(c.acceleration_clamp, 5);
  EXPECT_EQ(c.velocity_clamp, 1);
  // Inside every limit: passed through untouched.
  SafetyLayer fresh(l, kSafetyPeriod);
  fresh.restart({0.0}, 0.0);
  EXPECT_NEAR(fresh.filter(std::vector<double>{0.003}, st, 0.02).action[0], 0.003, 1e-15);
  EXPECT_EQ(fresh.snapshot().counters.total(), 0);
}

TEST(Safety, BrakesBeforeAValueBound) {
  ActionLimits l;
  l.min = {-1.0};
  l.max = {1.0};
  l.max_velocity = {5.0};
  l.max_acceleration = {20.0};
  l.max_step = {kUnlimited};
  SafetyLayer safety(l, kSafetyPeriod);
  safety.restart({0.0}, 0.0);
  double prev = 0.0, prev2 = 0.0, t = 0.0;
  const double alpha = 20.0 * kSafetyPeriod * kSafetyPeriod;
  for (int k = 0; k < 200; ++k) {
    t += kSafetyPeriod;
    safety.mark_fresh(t);
    const double a = safety.filter(std::vector<double>{1.0}, RobotStatus{}, t).action[0];
    ASSERT_LE(a, 1.0 + 1e-12);
    ASSERT_LE(std::abs(a - 2 * prev + prev2), alpha + 1e-12) << "tick " << k;
    prev2 = prev;
    prev = a;
  }
  EXPECT_NEAR(prev, 1.0, 1e-3);  // it still gets there
}

// A step in the request (0 → 0.9, a teleop key) is approached within the acceleration limit
// and reached without carrying past it; the way back down likewise.
TEST(Safety, AStepRequestIsReachedWithoutOvershoot) {
  ActionLimits l;
  l.min = {-2.0};
  l.max = {2.0};
  l.max_velocity = {2.0};
  l.max_acceleration = {4.0};
  l.max_step = {kUnlimited};
  SafetyLayer safety(l, kSafetyPeriod);
  safety.restart({0.0}, 0.0);
  const double alpha = 4.0 * kSafetyPeriod * kSafetyPeriod;
  double prev = 0.0, prev2 = 0.0, t = 0.0, peak = 0.0;
  auto run = [&](double target, int ticks) {
    for (int k = 0; k < ticks; ++k) {
      t += kSafetyPeriod;
      safety.mark_fresh(t);
      const double a = safety.filter(std::vector<double>{target}, RobotStatus{}, t).action[0];
      ASSERT_LE(std::abs(a - 2 * prev + prev2), alpha + 1e-12) << "tick " << k;
      peak = target > 0 ? std::max(peak, a) : std::min(peak, a);
      prev2 = prev;
      prev = a;
    }
  };
  run(0.9, 200);
  EXPECT_LE(peak, 0.9 + 1e-9) << "carried past the requested 0.9";
  EXPECT_NEAR(prev, 0.9, 1e-3);
  peak = 0.0;
  run(-0.5, 200);
  EXPECT_GE(peak, -0.5 - 1e-9) << "carried past the requested -0.5";
  EXPECT_NEAR(prev, -0.5, 1e-3);
}

TEST(Safety, NanChunksAreRejectedWhole) {
  SafetyLayer safety(test_limits(), kSafetyPeriod);
  safety.restart({0.0, 0.0, 0.0}, 0.0);
  auto chunk = chunk_of({0.1, 0.1, 0.1});
  chunk[2][1] = std::nan("");
  EXPECT_FALSE(safety.admit_chunk(chunk, 0.1));
  chunk[2][1] = INFINITY;
  EXPECT_FALSE(safety.admit_chunk(chunk, 0.1));
  EXPECT_FALSE(safety.admit_chunk(chunk_of({0.1, 0.1}), 0.1));  // wrong width
  EXPECT_EQ(safety.snapshot().counters.non_finite, 3);
  EXPECT_TRUE(safety.admit_chunk(chunk_of({0.1, 0.1, 0.1}), 0.1));
  // A non-finite action at a tick stops the robot instead of reaching it.
  const SafetyDecision d =
      safety.filter(std::vector<double>{0.0, std::nan(""), 0.0}, RobotStatus{}, 0.12);
  EXPECT_TRUE(d.stop);
  EXPECT_TRUE(d.action.empty());
}

TEST(Safety, StaleTimeoutStopsWithinTimeoutPlusOnePeriod) {
  SafetyConfig cfg;
  cfg.stale_timeout_s = 0.5;
  SafetyLayer safety(test_limits(), kSafetyPeriod, cfg);
  safety.restart({0.0, 0.0, 0.0}, 0.0);
  ASSERT_TRUE(safety.admit_chunk(chunk_of({0.0, 0.0, 0.0}), 1.0));
  const std::vector<double> a = {0.0, 0.0, 0.0};
  // Ticks every period after the last fresh chunk at t = 1.0: the first stop comes at the first
  // tick past 1.5, i.e. no later than 1.5 + one period.
  double first_stop = -1.0;
  for (int k = 1; k <= 40; ++k) {
    const double t = 1.0 + k * kSafetyPeriod + 0.003;
    if (safety.filter(a, RobotStatus{}, t).stop && first_stop < 0) first_stop = t;
  }
  ASSERT_GT(first_stop, 1.5);
  EXPECT_LE(first_stop, 1.5 + kSafetyPeriod);
  const SafetySnapshot s = safety.snapshot();
  EXPECT_TRUE(s.stale);
  EXPECT_EQ(s.counters.stale, 1);  // one event, not one per tick
  ASSERT_FALSE(s.recent.empty());
  EXPECT_EQ(s.recent.back().kind, InterventionKind::kStale);
  // A fresh chunk clears it.
  safety.admit_chunk(chunk_of({0.0, 0.0, 0.0}), 2.0);
  EXPECT_FALSE(safety.filter(a, RobotStatus{}, 2.01).stop);
  EXPECT_FALSE(safety.snapshot().stale);
}

TEST(Safety, EstopLatchesUntilReset) {
  SafetyLayer safety(test_limits(), kSafetyPeriod);
  safety.restart({0.0, 0.0, 0.0}, 0.0);
  const std::vector<double> a = {0.01, 0.01, 0.0};
  safety.admit_chunk(chunk_of(a), 0.0);
  EXPECT_FALSE(safety.filter(a, RobotStatus{}, 0.02).stop);
  safety.estop("test button", 0.03);
  for (int k = 0; k < 50; ++k) {
    const double t = 0.04 + k * kSafetyPeriod;
    safety.admit_chunk(chunk_of(a), t);  // fresh commands do not clear it
    EXPECT_TRUE(safety.filter(a, RobotStatus{}, t).stop);
  }
  EXPECT_TRUE(safety.latched());
  EXPECT_NE(safety.snapshot().latch_reason.find("test button"), std::string::npos);
  EXPECT_FALSE(
      safety.check_command(R"({"action": "move", "params": {"distance": 1.0}})", 1.0).allowed);
  safety.reset_estop(2.0);
  EXPECT_FALSE(safety.latched());
  EXPECT_TRUE(safety.held());
  EXPECT_TRUE(safety.resume(2.01));
  EXPECT_FALSE(safety.filter(a, RobotStatus{}, 2.02).stop);
  EXPECT_EQ(safety.snapshot().counters.estop, 1);
}

TEST(Safety, ResetHoldsTheRobotUntilResume) {
  SafetyLayer safety(test_limits(), kSafetyPeriod);
  safety.restart({0.0, 0.0, 0.0}, 0.0);
  const std::vector<double> a = {0.01, 0.01, 0.0};
  const char* move = R"({"action": "move", "params": {"distance": 1.0}})";
  safety.reset_estop(0.01);  // nothing latched: nothing to hold
  EXPECT_FALSE(safety.held());
  safety.admit_chunk(chunk_of(a), 0.01);
  EXPECT_FALSE(safety.filter(a, RobotStatus{}, 0.02).stop);
  safety.estop("button", 0.03);
  EXPECT_FALSE(safety.resume(0.04));  // no start while latched
  EXPECT_TRUE(safety.latched());
  safety.reset_estop(0.05);
  EXPECT_FALSE(safety.latched());
  EXPECT_TRUE(safety.held());
  EXPECT_TRUE(safety.stopped());
  // Fresh chunks and valid commands keep arriving; none of them moves the robot.
  for (int k = 0; k < 100; ++k) {
    const double t = 0.06 + k * kSafetyPeriod;
    safety.admit_chunk(chunk_of(a), t);
    const SafetyDecision d = safety.filter(a, RobotStatus{}, t);
    EXPECT_TRUE(d.stop);
    EXPECT_TRUE(d.action.empty());
    EXPECT_NE(d.reason.find("until the operator starts"), std::string::npos) << d.reason;
    EXPECT_FALSE(safety.check_command(move, t).allowed);
  }
  SafetySnapshot s = safety.snapshot();
  EXPECT_TRUE(s.held);
  EXPECT_FALSE(s.stale);  // an operator's hold is not a stale policy
  EXPECT_EQ(s.counters.command_refused, 0);
  EXPECT_EQ(safety_state(s, 2.1), "held");
  // An e-stop during the hold latches again; the hold needs a new reset.
  safety.estop("again", 2.1);
  EXPECT_FALSE(safety.held());
  EXPECT_FALSE(safety.resume(2.11));
  safety.reset_estop(2.12);
  EXPECT_TRUE(safety.resume(2.13));
  EXPECT_FALSE(safety.stopped());
  safety.admit_chunk(chunk_of(a), 2.14);
  EXPECT_FALSE(safety.filter(a, RobotStatus{}, 2.15).stop);
  EXPECT_TRUE(safety.check_command(move, 2.16).allowed);
}

TEST(Safety, GroupsPinsAndStatePerEpisode) {
  SafetyConfig cfg;
  cfg.recent_capacity = 4;
  ActionLimits l = test_limits();
  SafetyLayer safety(l, kSafetyPeriod, cfg);
  safety.restart({0.0, 0.0, 0.0}, 0.0);
  safety.begin_episode(0.0);
  double t = 0.0;
  // A flood of clamps of alternating kinds, an e-stop in the middle of it.
  auto flood = [&](int ticks) {
    for (int k = 0; k < ticks; ++k) {
      t += kSafetyPeriod;
      safety.mark_fresh(t);
      const double sign = (k / 3) % 2 == 0 ? 1.0 : -1.0;
      safety.filter(std::vector<double>{5.0 * sign, 5.0 * sign, 5.0 * sign}, RobotStatus{}, t);
    }
  };
  flood(50);
  EXPECT_EQ(safety_state(safety.snapshot(), t), "intervening");
  safety.estop("operator", t);
  const double estop_s = t;
  safety.reset_estop(t);
  safety.resume(t);
  flood(200);
  SafetySnapshot s = safety.snapshot();
  ASSERT_EQ(s.recent.size(), 4u);
  for (const Intervention& i : s.recent) EXPECT_NE(i.kind, InterventionKind::kEstop);
  ASSERT_EQ(s.pinned.size(), 1u);  // the ring lost it; the pin keeps it
  EXPECT_EQ(s.pinned[0].kind, InterventionKind::kEstop);
  EXPECT_EQ(s.pinned[0].reason, "operator");
  EXPECT_DOUBLE_EQ(s.pinned[0].time_s, estop_s);
  // One group per kind, counts adding up to the episode's counters.
  std::int64_t grouped = 0;
  for (std::size_t i = 0; i < s.groups.size(); ++i) {
    for (std::size_t j = i + 1; j < s.groups.size(); ++j) {
      EXPECT_NE(s.groups[i].kind, s.groups[j].kind);
    }
    if (i > 0) {
      EXPECT_GE(s.groups[i - 1].last_s, s.groups[i].last_s);  // newest first
    }
    grouped += s.groups[i].count;
  }
  EXPECT_GT(s.groups.size(), 1u);
  EXPECT_EQ(grouped, s.episode_counters.total());
  EXPECT_EQ(s.episode_counters.estop, 1);
  EXPECT_EQ(safety_state(s, t), "intervening");
  EXPECT_EQ(safety_state(s, t + kInterveningWindowS + 0.1), "ok");
  // A new episode: its counters, groups and pins start empty; the lifetime counters stay.
  safety.begin_episode(t + 1.0);
  s = safety.snapshot();
  EXPECT_EQ(s.episode_counters.total(), 0);
  EXPECT_TRUE(s.groups.empty());
  EXPECT_TRUE(s.pinned.empty());
  EXPECT_EQ(s.counters.estop, 1);
  EXPECT_DOUBLE_EQ(s.episode_start_s, t + 1.0);
  EXPECT_EQ(safety_state(s, t + 1.0), "ok");
  safety.estop("collision test", t + 2.0);
  EXPECT_EQ(safety_state(safety.snapshot(), t + 2.0), "latched");
  EXPECT_EQ(safety.snapshot().latch_kind, InterventionKind::kEstop);
}

TEST(Safety, CollisionFallAndWorkspaceLatch) {
  ActionLimits l = test_limits();
  l.workspace_min = {-2.0, -2.0};
  l.workspace_max = {2.0, 2.0};
  SafetyLayer safety(l, kSafetyPeriod);
  const std::vector<double> a = {0.0, 0.0, 0.0};
  RobotStatus st;
  st.position = {0.0, 0.0};
  safety.restart(a, 0.0);
  safety.admit_chunk(chunk_of(a), 0.0);
  EXPECT_FALSE(safety.filter(a, st, 0.02).stop);
  st.position = {2.5, 0.0};
  EXPECT_TRUE(safety.filter(a, st, 0.04).stop);
  EXPECT_EQ(safety.snapshot().counters.workspace, 1);
  safety.reset_estop(0.05);
  st.position = {0.0, 0.0};
  st.collision = true;
  EXPECT_TRUE(safety.filter(a, st, 0.06).stop);
  st.collision = false;
  EXPECT_TRUE(safety.filter(a, st, 0.08).stop);  // latched, though the contact is gone
  EXPECT_EQ(safety.snapshot().counters.collision, 1);
  safety.reset_estop(0.09);
  st.fallen = true;
  EXPECT_TRUE(safety.check_status(st, 0.1));
  EXPECT_EQ(safety.snapshot().counters.fall, 1);
}

TEST(Safety, JsonCommandsAreClampedOrRefused) {
  ActionLimits l = test_limits();
  l.max_command_distance_m = 2.0;
  l.max_command_angle_deg = 90.0;
  SafetyLayer safety(l, kSafetyPeriod);
  CommandCheck c = safety.check_command(R"({"action": "move", "params": {"distance": 4.5}})", 0);
  EXPECT_TRUE(c.allowed);
  // The canonical text, as in the recorded labels (vla::JsonCommand::to_json_text).
  EXPECT_EQ(c.command, R"({"action": "move", "params": {"distance": 2.0}})");
  c = safety.check_command(
      R"({"action": "rotate", "params": {"angle": 120, "is_clockwise": true}})", 0);
  EXPECT_TRUE(c.allowed);
  EXPECT_EQ(c.command, R"({"action": "rotate", "params": {"angle": 90, "is_clockwise": true}})");
  EXPECT_FALSE(safety.check_command("{not json", 0).allowed);
  const SafetyCounters n = safety.snapshot().counters;
  EXPECT_EQ(n.command_clamp, 2);
  EXPECT_EQ(n.command_refused, 1);
}

TEST(Safety, RecentInterventionsMergeRepeatsAndStayBounded) {
  SafetyConfig cfg;
  cfg.recent_capacity = 3;
  ActionLimits l = test_limits();
  l.max_acceleration[0] = kUnlimited;  // so the x clamp is always the velocity one
  SafetyLayer safety(l, kSafetyPeriod, cfg);
  safety.restart({0.0, 0.0, 0.0}, 0.0);
  for (int k = 1; k <= 10; ++k) {
    safety.mark_fresh(k * kSafetyPeriod);
    safety.filter(std::vector<double>{5.0, 0.0, 0.0}, RobotStatus{}, k * kSafetyPeriod);  // clamped
  }
  SafetySnapshot s = safety.snapshot();
  ASSERT_EQ(s.recent.size(), 1u);
  EXPECT_EQ(s.recent[0].count, 10);
  EXPECT_EQ(s.recent[0].kind, InterventionKind::kVelocityClamp);
  for (int k = 0; k < 5; ++k) safety.admit_chunk(chunk_of({NAN, 0.0, 0.0}), 1.0 + k);
  safety.estop("a", 7.0);
  s = safety.snapshot();
  ASSERT_EQ(s.recent.size(), 3u);  // the clamp, the merged NaN entry, the e-stop
  EXPECT_EQ(s.recent[1].count, 5);
  EXPECT_EQ(s.counters.total(), 10 + 5 + 1);
  safety.check_command("{bad", 8.0);  // refused while latched: a fourth kind
  s = safety.snapshot();
  ASSERT_EQ(s.recent.size(), 3u);  // the oldest (the clamp) went
  EXPECT_EQ(s.recent.front().kind, InterventionKind::kNonFinite);
  EXPECT_EQ(s.recent.back().kind, InterventionKind::kCommandRefused);
}

}  // namespace
}  // namespace vla::runtime
