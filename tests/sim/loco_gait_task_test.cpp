// The loco world's RL tasks for its low-level controller: shapes, determinism across threads,
// episode ends, the curriculum switch, and that the robot stands on the nominal pose.
#include <gtest/gtest.h>

#include <cmath>

#include "vla/core/error.h"
#include "vla/sim/registry.h"
#include "vla/sim/rl_task.h"
#include "vla/sim/worlds/loco/loco_gait_io.h"

namespace vla::sim {
namespace {

std::unique_ptr<RlTask> make(const std::string& name, int envs, int threads,
                             std::map<std::string, double> settings = {}) {
  RlOptions o;
  o.num_envs = envs;
  o.threads = threads;
  o.settings = std::move(settings);
  return find_world("loco").make_rl_task(name, o);
}

TEST(LocoGaitTask, OffersLmoAndVelocityAndNamesThemForAnUnknownOne) {
  const World& w = find_world("loco");
  EXPECT_EQ(w.rl_tasks(), (std::vector<std::string>{"lmo", "velocity"}));
  try {
    make("run", 2, 1);
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lmo, velocity"), std::string::npos) << e.what();
  }
  try {
    make("lmo", 2, 1, {{"episode_seconds", 3.0}});
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("episode_s"), std::string::npos) << e.what();
  }
  EXPECT_THROW(find_world("nav").make_rl_task("lmo", RlOptions{}), Error);
}

TEST(LocoGaitTask, SpecMatchesTheControllerLayoutAndBadActionsAreRefused) {
  auto task = make("lmo", 3, 1);
  const RlSpec& s = task->spec();
  EXPECT_EQ(s.observation_dim, loco::kGaitObservationDim);
  EXPECT_EQ(s.action_dim, loco::kGaitActionDim);
  EXPECT_EQ(static_cast<int>(s.observation_names.size()), s.observation_dim);
  EXPECT_EQ(static_cast<int>(s.action_names.size()), s.action_dim);
  EXPECT_EQ(s.max_episode_steps, 500);  // 10 s at 50 Hz
  EXPECT_EQ(s.phases, 2);
  const auto obs = task->reset(1);
  ASSERT_EQ(obs.size(), 3u * s.observation_dim);
  RlStepResult r;
  EXPECT_THROW(task->step(std::vector<float>(5, 0.0f), r), Error);
  std::vector<float> nan(3 * s.action_dim, 0.0f);
  nan[4] = std::nanf("");
  EXPECT_THROW(task->step(nan, r), Error);
  EXPECT_THROW(task->set_phase(0), Error);
  EXPECT_THROW(task->set_phase(3), Error);
  EXPECT_NO_THROW(task->set_phase(2));
}

// Holding the nominal pose (all-zero actions) the robot stands: no falls in 2 s, the base near
// the commanded stance, the reward positive. Any broken model, gain or frame convention shows
// here first.
TEST(LocoGaitTask, TheNominalPoseStandsAndTheTermsAreReported) {
  auto task = make("velocity", 4, 1);
  task->reset(2);
  RlStepResult r;
  const std::vector<float> zero(4 * loco::kGaitActionDim, 0.0f);
  int falls = 0;
  double err_height = 0.0;
  for (int t = 0; t < 100; ++t) {
    task->step(zero, r);
    for (auto f : r.terminated) falls += f;
    err_height = r.terms.at("err_height");
  }
  EXPECT_EQ(falls, 0);
  EXPECT_LT(err_height, 0.06);
  EXPECT_GT(r.terms.at("reward"), 0.0);
  for (const char* k : {"r_lin", "r_yaw", "p_torque", "p_drift", "err_forward", "falls"}) {
    EXPECT_EQ(r.terms.count(k), 1u) << k;
  }
}

// The environments are stepped on several threads; the results must not depend on how many.
TEST(LocoGaitTask, ResultsDoNotDependOnTheThreadCount) {
  auto one = make("lmo", 4, 1), two = make("lmo", 4, 2);
  auto a = one->reset(9), b = two->reset(9);
  EXPECT_EQ(a, b);
  RlStepResult ra, rb;
  std::vector<float> act(4 * loco::kGaitActionDim);
  for (int t = 0; t < 20; ++t) {
    for (std::size_t k = 0; k < act.size(); ++k) act[k] = 0.3f * std::sin(0.7f * t + k);
    one->step(act, ra);
    two->step(act, rb);
    ASSERT_EQ(ra.observations, rb.observations) << "step " << t;
    ASSERT_EQ(ra.rewards, rb.rewards) << "step " << t;
  }
}

// An episode ends at its step budget as truncated (not terminated), hands back its last
// observation for bootstrapping and starts the next one at once.
TEST(LocoGaitTask, TruncatesAtTheBudgetAndRestartsWithAFinalObservation) {
  auto task = make("lmo", 2, 1, {{"episode_s", 0.1}});  // 5 steps
  ASSERT_EQ(task->spec().max_episode_steps, 5);
  task->reset(4);
  RlStepResult r;
  const std::vector<float> zero(2 * loco::kGaitActionDim, 0.0f);
  for (int t = 0; t < 4; ++t) {
    task->step(zero, r);
    EXPECT_EQ(r.truncated[0], 0) << t;
  }
  task->step(zero, r);
  EXPECT_EQ(r.truncated[0], 1);
  EXPECT_EQ(r.terminated[0], 0);
  const int d = task->spec().observation_dim;
  // The restarted episode's observation is not the final one (a new clock, heading, command).
  bool differs = false;
  for (int k = 0; k < d; ++k) differs = differs || r.observations[k] != r.final_observations[k];
  EXPECT_TRUE(differs);
}

// A robot thrown on its back ends the episode as terminated, with the fall penalty.
TEST(LocoGaitTask, FlailingLegsEndInAFallThatTerminates) {
  auto task = make("velocity", 1, 1);
  task->reset(5);
  RlStepResult r;
  std::vector<float> act(loco::kGaitActionDim);
  bool fell = false;
  for (int t = 0; t < 500 && !fell; ++t) {
    // Abduct all legs fully one way and fold the knees: the base drops onto the floor.
    for (int leg = 0; leg < 4; ++leg) {
      act[3 * leg] = 1.0f;
      act[3 * leg + 1] = -1.0f;
      act[3 * leg + 2] = 1.0f;
    }
    task->step(act, r);
    fell = r.terminated[0] == 1;
  }
  EXPECT_TRUE(fell);
  EXPECT_LT(r.rewards[0], 0.0f);
}

}  // namespace
}  // namespace vla::sim

namespace vla::sim {
namespace {

// The test protocol (walk, stop, sidestep, stop, back, stop, turn, stop, sidestep, stop) runs
// one 22 s episode and counts what it measures: five stops after motion, nine segments whose
// yaw flag is 0, no falls for a robot that holds its nominal pose.
TEST(LocoGaitTask, TheProtocolMeasuresStopsYawDriftAndFalls) {
  auto task = make("lmo", 1, 1, {{"protocol", 1}, {"disturb", 0}});
  ASSERT_EQ(task->spec().max_episode_steps, 1100);
  task->reset(3);
  RlStepResult r;
  const std::vector<float> zero(loco::kGaitActionDim, 0.0f);
  for (int t = 0; t < 1100; ++t) task->step(zero, r);
  EXPECT_EQ(r.truncated[0], 1);
  const auto m = task->metrics();
  EXPECT_EQ(m.at("stops"), 5);
  EXPECT_EQ(m.at("straight_segments"), 9);
  EXPECT_EQ(m.at("walks"), 4);         // forward, left, back, right
  EXPECT_LT(m.at("walk_ratio"), 0.2);  // standing on the nominal pose it does not walk
  EXPECT_EQ(m.at("falls"), 0);
  EXPECT_NEAR(m.at("simulated_hours"), 22.0 / 3600.0, 1e-9);
  // Standing still on the nominal pose, it barely moves or turns.
  EXPECT_LT(m.at("stop_error_m"), 0.05);
  EXPECT_LT(m.at("yaw_drift_deg"), 3.0);
  EXPECT_THROW(make("lmo", 1, 1, {{"protocol", 0.5}}), Error);  // a whole-number setting
}

}  // namespace
}  // namespace vla::sim
