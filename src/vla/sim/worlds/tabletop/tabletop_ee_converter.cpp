#include "vla/sim/worlds/tabletop/tabletop_ee_converter.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vla/core/error.h"
#include "vla/sim/worlds/tabletop/tabletop_env.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"

namespace vla::sim::tabletop {
namespace {

constexpr std::size_t kEeValues = 7;  // dx dy dz drx dry drz gripper

}  // namespace

EeDeltaToJoints::EeDeltaToJoints() {
  TabletopConfig config;
  config.render = false;
  env_ = std::make_unique<TabletopEnv>(config);
  TaskSpec task;
  task.action_interface = ActionInterface::kJointPosition;
  env_->reset(0, task);  // builds the model the IK solves on
}

EeDeltaToJoints::~EeDeltaToJoints() = default;

std::vector<std::vector<double>> EeDeltaToJoints::convert(
    const std::vector<std::vector<double>>& actions, const std::vector<double>& state) {
  if (state.size() < static_cast<std::size_t>(kArmJoints)) {
    throw_invalid_argument("tabletop ee_delta conversion needs the " + std::to_string(kArmJoints) +
                           " joint positions in the state, got " + std::to_string(state.size()) +
                           " values");
  }
  const TabletopConfig& c = env_->config();
  const ArmSpec& arm = arm_spec();
  JointVector q{};
  for (int i = 0; i < kArmJoints; ++i) q[i] = state[static_cast<std::size_t>(i)];
  std::vector<std::vector<double>> out;
  out.reserve(actions.size());
  for (const std::vector<double>& a : actions) {
    if (a.size() != kEeValues) {
      throw_invalid_argument(
          "an ee_delta action has 7 values (dx dy dz drx dry drz gripper), got " +
          std::to_string(a.size()));
    }
    for (double v : a) {
      if (!std::isfinite(v)) throw_invalid_argument("ee_delta action values must be finite");
    }
    std::vector<double> row(kArmJoints + 1);
    const bool still = std::all_of(a.begin(), a.begin() + 6, [](double v) { return v == 0.0; });
    if (!still) {  // a zero delta holds the joints exactly (IK would only get close)
      const std::array<double, 3> dp = {a[0], a[1], a[2]}, dr = {a[3], a[4], a[5]};
      const IkResult ik = env_->ik().solve(offset_pose(env_->ik().forward(q), dp, dr), q);
      for (int i = 0; i < kArmJoints; ++i) {
        const double lo = std::max(arm.lower[i], q[i] - c.max_target_step_rad);
        const double hi = std::min(arm.upper[i], q[i] + c.max_target_step_rad);
        q[i] = std::clamp(ik.q[i], lo, hi);
      }
    }
    for (int i = 0; i < kArmJoints; ++i) row[static_cast<std::size_t>(i)] = q[i];
    row[kArmJoints] = std::clamp(a[6], 0.0, 1.0);
    out.push_back(std::move(row));
  }
  return out;
}

}  // namespace vla::sim::tabletop
