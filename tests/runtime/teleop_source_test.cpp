// TeleopSource (runtime/teleop_source.h) on the real worlds, with an injected clock: the dead
// man (rows after deadman_s are still, at once after release), the command checks (count, NaN,
// bounds; a refused command leaves the previous one), and the arm's conversion of end-effector
// deltas into joint-position targets, checked by stepping the real tabletop env with them.
#include "vla/runtime/teleop_source.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vla/core/error.h"
#include "vla/sim/registry.h"
#include "vla/sim/world.h"

namespace vla::runtime {
namespace {

struct FakeClock {
  double now = 100.0;
  TeleopSource::Clock fn() {
    return [this] { return now; };
  }
};

ActionRequest request_with_state(std::vector<double> state) {
  ActionRequest r;
  r.sequence = 7;
  r.observation.state = std::move(state);
  return r;
}

TEST(TeleopSource, NavCommandsTwistsUntilTheDeadManTimesOut) {
  FakeClock clock;
  TeleopConfig cfg;
  cfg.deadman_s = 0.1;
  cfg.horizon = 10;
  cfg.dt_s = 0.02;
  TeleopSource source(sim::find_world("nav"), cfg, clock.fn());
  EXPECT_EQ(source.info().action_dim, 2);
  EXPECT_EQ(source.info().head, "teleop");
  EXPECT_EQ(source.status().interface, "twist");

  // No command yet: a still chunk.
  ActionReply r = source.infer(request_with_state({}));
  ASSERT_EQ(r.actions.size(), 10u);
  for (const auto& row : r.actions) EXPECT_EQ(row, (std::vector<double>{0.0, 0.0}));

  source.command({0.4, -0.3});
  clock.now += 0.03;
  r = source.infer(request_with_state({}));
  EXPECT_EQ(r.sequence, 7u);
  EXPECT_DOUBLE_EQ(r.dt_s, 0.02);
  // Rows at +0.03 + k*0.02 before 0.1 after the command: k = 0..3 carry it, the rest are still.
  for (int k = 0; k < 10; ++k) {
    const std::vector<double> want =
        k <= 3 ? std::vector<double>{0.4, -0.3} : std::vector<double>{0.0, 0.0};
    EXPECT_EQ(r.actions[k], want) << "row " << k;
  }
  EXPECT_TRUE(source.status().active);

  clock.now += 0.1;  // past the dead man
  EXPECT_FALSE(source.status().active);
  r = source.infer(request_with_state({}));
  for (const auto& row : r.actions) EXPECT_EQ(row, (std::vector<double>{0.0, 0.0}));

  source.command({0.2, 0.0});
  source.release();  // the page's stop: still at once, not after the timeout
  r = source.infer(request_with_state({}));
  EXPECT_EQ(r.actions.front(), (std::vector<double>{0.0, 0.0}));
  EXPECT_FALSE(source.status().active);
}

TEST(TeleopSource, RefusesWrongCountNanAndOutOfRangeKeepingThePreviousCommand) {
  FakeClock clock;
  TeleopSource source(sim::find_world("nav"), TeleopConfig{}, clock.fn());
  const sim::ActionSpace& space = source.command_space();
  ASSERT_EQ(space.dim(), 2);
  source.command({0.1, 0.1});
  EXPECT_THROW(source.command({0.1}), Error);
  EXPECT_THROW(source.command({0.1, 0.1, 0.1}), Error);
  EXPECT_THROW(source.command({std::numeric_limits<double>::quiet_NaN(), 0.0}), Error);
  EXPECT_THROW(source.command({std::numeric_limits<double>::infinity(), 0.0}), Error);
  try {
    source.command({space.max[0] + 1.0, 0.0});
    FAIL() << "an out-of-range command was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(v)"), std::string::npos) << e.what();
  }
  const TeleopStatus st = source.status();
  EXPECT_EQ(st.commands, 1);
  EXPECT_EQ(st.rejected, 5);
  EXPECT_EQ(st.command, (std::vector<double>{0.1, 0.1}));
  const ActionReply r = source.infer(request_with_state({}));
  EXPECT_EQ(r.actions.front(), (std::vector<double>{0.1, 0.1}));
}

TEST(TeleopSource, ArmEndEffectorDeltasBecomeJointTargetsThatMoveTheHand) {
  const sim::World& world = sim::find_world("tabletop");
  ASSERT_EQ(world.features().actions.front().interface, sim::ActionInterface::kJointPosition);
  FakeClock clock;
  TeleopConfig cfg;
  cfg.horizon = 5;
  TeleopSource source(world, cfg, clock.fn());
  EXPECT_EQ(source.status().interface, "ee_delta");
  EXPECT_EQ(source.command_space().dim(), 7);
  EXPECT_EQ(source.info().action_dim, 7);  // 6 joints + gripper

  sim::EnvOptions options;
  options.render = false;
  options.control_hz = 50;
  std::unique_ptr<sim::Env> env = world.make_env(options);
  sim::TaskSpec task;
  task.action_interface = sim::ActionInterface::kJointPosition;
  Observation obs = env->reset(3, task);
  ASSERT_GE(obs.state.size(), 6u);
  const std::vector<double> start_pos = world.motion(*env).position;
  ASSERT_EQ(start_pos.size(), 3u);

  // Still (no command): the rows hold the measured joints exactly, gripper open.
  ActionReply still = source.infer(request_with_state(obs.state));
  ASSERT_EQ(still.actions.size(), 5u);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(still.actions[0][i], obs.state[i]);
  EXPECT_DOUBLE_EQ(still.actions[0][6], 1.0);

  // Up 4 mm per step with the gripper at 0.2, for 40 control steps (re-asked every 5).
  for (int round = 0; round < 8; ++round) {
    clock.now += 5 * cfg.dt_s;
    source.command({0.0, 0.0, 0.004, 0.0, 0.0, 0.0, 0.2});
    const ActionReply r = source.infer(request_with_state(obs.state));
    ASSERT_EQ(r.actions.size(), 5u);
    for (const auto& row : r.actions) {
      ASSERT_EQ(row.size(), 7u);
      EXPECT_DOUBLE_EQ(row[6], 0.2);
      obs = env->step(sim::Action::vector(row)).observation;
    }
  }
  const std::vector<double> end_pos = world.motion(*env).position;
  // Mostly straight up: 40 × 4 mm = 0.16 m commanded; the IK trades a little drift for keeping
  // the tool's orientation.
  const double rise = end_pos[2] - start_pos[2];
  const double drift = std::hypot(end_pos[0] - start_pos[0], end_pos[1] - start_pos[1]);
  EXPECT_GT(rise, 0.12) << "z " << start_pos[2] << " -> " << end_pos[2];
  EXPECT_LT(rise, 0.2);
  EXPECT_LT(drift, 0.3 * rise) << "x " << start_pos[0] << " -> " << end_pos[0];

  // Chunks chain: one asked for two periods into the last continues its targets (its first row
  // is the last one's third) whatever the measurement says, so refreshing often adds no speed.
  source.command({0.0, 0.0, 0.004, 0.0, 0.0, 0.0, 0.2});
  const ActionReply a = source.infer(request_with_state(obs.state));
  clock.now += 2 * cfg.dt_s;
  source.command({0.0, 0.0, 0.004, 0.0, 0.0, 0.0, 0.2});
  const ActionReply b = source.infer(request_with_state(obs.state));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(b.actions[0][i], a.actions[2][i], 1e-9) << "joint " << i;
  // ... unless the targets ran too far ahead of the joints (a blocked arm): then from the joints.
  std::vector<double> blocked = obs.state;
  blocked[1] += 2 * kMaxTargetLeadRad;
  clock.now += cfg.dt_s;
  source.release();
  const ActionReply c = source.infer(request_with_state(blocked));
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(c.actions[0][i], blocked[i]);

  // A converter needs the joints: a state too short is refused, not guessed.
  EXPECT_THROW(source.infer(request_with_state({0.1, 0.2})), Error);
}

}  // namespace
}  // namespace vla::runtime
