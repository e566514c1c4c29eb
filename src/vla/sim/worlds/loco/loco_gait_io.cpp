#include "vla/sim/worlds/loco/loco_gait_io.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vla::sim::loco {
namespace {

constexpr double kLegM = kThighM + kShankM;

float stance_input(double stance_m) {
  return static_cast<float>((stance_m - 0.31) / 0.07);
}

}  // namespace

std::array<float, 4> command_input(const LocoCommand& f) {
  return {static_cast<float>(f.forward), static_cast<float>(f.lateral), static_cast<float>(f.yaw),
          stance_input(f.stance_m)};
}

std::array<float, 4> command_input(const VelocityCommand& v) {
  return {static_cast<float>(v.forward / kCruiseForward),
          static_cast<float>(v.lateral / kCruiseLateral),
          static_cast<float>(v.yaw_rate / kCruiseYaw), stance_input(v.stance_m)};
}

GaitObservation gait_observation(const GaitInputs& in) {
  GaitObservation o{};
  int k = 0;
  for (double w : in.base.angular_vel) o[k++] = static_cast<float>(0.25 * w);
  for (double g : in.base.gravity) o[k++] = static_cast<float>(g);
  for (float c : in.command) o[k++] = c;
  const auto nominal = nominal_leg_pose(in.stance_m);
  for (int i = 0; i < kLegJoints; ++i) o[k++] = static_cast<float>(in.leg_q[i] - nominal[i]);
  for (int i = 0; i < kLegJoints; ++i) o[k++] = static_cast<float>(0.05 * in.leg_qd[i]);
  for (float a : in.previous) o[k++] = a;
  for (double q : in.upper_q) o[k++] = static_cast<float>(q);
  const double phase = 2.0 * std::numbers::pi * kGaitHz * in.clock_s;
  o[k++] = static_cast<float>(std::sin(phase));
  o[k++] = static_cast<float>(std::cos(phase));
  return o;
}

GaitInputs read_gait_inputs(const LocoBody& body, const mjData* d) {
  GaitInputs in;
  in.base = body.base(d);
  in.leg_q = body.leg_q(d);
  in.leg_qd = body.leg_qd(d);
  in.upper_q = body.upper_q(d);
  return in;
}

std::array<double, kLegJoints> nominal_leg_pose(double stance_m) {
  const double h = std::clamp(stance_m, kMinStanceM, kMaxStanceM) - kFootM;
  const double hip = std::acos(std::clamp(h / kLegM, 0.0, 1.0));
  std::array<double, kLegJoints> q{};
  for (int leg = 0; leg < 4; ++leg) {
    q[3 * leg] = 0.0;
    q[3 * leg + 1] = hip;
    q[3 * leg + 2] = -2.0 * hip;
  }
  return q;
}

std::array<double, kLegJoints> leg_targets(const GaitAction& action, double stance_m) {
  auto q = nominal_leg_pose(stance_m);
  const auto& r = leg_joint_ranges();
  for (int i = 0; i < kLegJoints; ++i) {
    const double a = std::clamp(static_cast<double>(action[i]), -1.0, 1.0);
    q[i] = std::clamp(q[i] + kActionScaleRad * a, r[i][0], r[i][1]);
  }
  return q;
}

const std::vector<std::string>& gait_observation_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"ang_vel_x", "ang_vel_y", "ang_vel_z",   "gravity_x",
                                  "gravity_y", "gravity_z", "cmd_forward", "cmd_lateral",
                                  "cmd_yaw",   "cmd_stance"};
    for (const char* group : {"q_", "qd_", "prev_"}) {
      for (const auto& j : leg_joint_names()) n.push_back(group + j);
    }
    for (const auto& j : upper_joint_names()) n.push_back("q_" + j);
    n.push_back("clock_sin");
    n.push_back("clock_cos");
    return n;
  }();
  return names;
}

const std::vector<std::string>& gait_action_names() {
  return leg_joint_names();
}

}  // namespace vla::sim::loco
