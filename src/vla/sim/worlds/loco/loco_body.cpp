#include "vla/sim/worlds/loco/loco_body.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vla/core/error.h"

namespace vla::sim::loco {
namespace {

int id_of(const mjModel* m, int type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw_invalid_argument("loco robot: the model has no '" + name + "'");
  return id;
}

}  // namespace

LocoBody::LocoBody(const mjModel* m) {
  const int free = id_of(m, mjOBJ_JOINT, "base_free");
  base_qpos_ = m->jnt_qposadr[free];
  base_qvel_ = m->jnt_dofadr[free];
  for (int i = 0; i < kLegJoints; ++i) {
    const int j = id_of(m, mjOBJ_JOINT, leg_joint_names()[i]);
    leg_qpos_[i] = m->jnt_qposadr[j];
    leg_qvel_[i] = m->jnt_dofadr[j];
    leg_act_[i] = id_of(m, mjOBJ_ACTUATOR, leg_joint_names()[i]);
  }
  for (int i = 0; i < kUpperJoints; ++i) {
    const int j = id_of(m, mjOBJ_JOINT, upper_joint_names()[i]);
    upper_qpos_[i] = m->jnt_qposadr[j];
    upper_act_[i] = id_of(m, mjOBJ_ACTUATOR, upper_joint_names()[i]);
  }
  const char* sides[kGrippers] = {"l", "r"};
  for (int g = 0; g < kGrippers; ++g) {
    const std::string s = sides[g];
    finger_qpos_[g] = m->jnt_qposadr[id_of(m, mjOBJ_JOINT, s + "_finger0")];
    finger_qpos2_[g] = m->jnt_qposadr[id_of(m, mjOBJ_JOINT, s + "_finger1")];
    gripper_act_[g] = id_of(m, mjOBJ_ACTUATOR, s + "_gripper");
  }
  floor_ = id_of(m, mjOBJ_GEOM, "floor");
  base_geom_ = id_of(m, mjOBJ_GEOM, "base_body");
  torso_geom_ = id_of(m, mjOBJ_GEOM, "torso_body");
  head_geom_ = id_of(m, mjOBJ_GEOM, "head");
}

BaseState LocoBody::base(const mjData* d) const {
  BaseState b;
  const mjtNum* q = d->qpos + base_qpos_;
  const mjtNum* v = d->qvel + base_qvel_;
  b.x = q[0];
  b.y = q[1];
  b.z = q[2];
  mjtNum r[9];
  mju_quat2Mat(r, q + 3);  // body to world, row-major
  b.yaw = std::atan2(r[3], r[0]);
  // The base frame's view of world -z is minus the third row of R (R^T e_z).
  for (int k = 0; k < 3; ++k) b.gravity[k] = -r[6 + k];
  // A free joint's angular velocity is already in the body frame.
  for (int k = 0; k < 3; ++k) b.angular_vel[k] = v[3 + k];
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  b.heading_vel = {c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]};
  return b;
}

std::array<double, kLegJoints> LocoBody::leg_q(const mjData* d) const {
  std::array<double, kLegJoints> q{};
  for (int i = 0; i < kLegJoints; ++i) q[i] = d->qpos[leg_qpos_[i]];
  return q;
}

std::array<double, kLegJoints> LocoBody::leg_qd(const mjData* d) const {
  std::array<double, kLegJoints> q{};
  for (int i = 0; i < kLegJoints; ++i) q[i] = d->qvel[leg_qvel_[i]];
  return q;
}

std::array<double, kUpperJoints> LocoBody::upper_q(const mjData* d) const {
  std::array<double, kUpperJoints> q{};
  for (int i = 0; i < kUpperJoints; ++i) q[i] = d->qpos[upper_qpos_[i]];
  return q;
}

std::array<double, kGrippers> LocoBody::grippers(const mjData* d) const {
  std::array<double, kGrippers> g{};
  for (int i = 0; i < kGrippers; ++i) g[i] = d->qpos[finger_qpos_[i]] / kFingerOpenM;
  return g;
}

std::array<double, kLegJoints> LocoBody::leg_torque(const mjData* d) const {
  std::array<double, kLegJoints> t{};
  for (int i = 0; i < kLegJoints; ++i) t[i] = d->actuator_force[leg_act_[i]];
  return t;
}

std::array<double, kLegJoints> LocoBody::leg_targets_now(const mjData* d) const {
  std::array<double, kLegJoints> q{};
  for (int i = 0; i < kLegJoints; ++i) q[i] = d->ctrl[leg_act_[i]];
  return q;
}

std::array<double, kUpperJoints> LocoBody::upper_targets_now(const mjData* d) const {
  std::array<double, kUpperJoints> q{};
  for (int i = 0; i < kUpperJoints; ++i) q[i] = d->ctrl[upper_act_[i]];
  return q;
}

void LocoBody::set_leg_targets(mjData* d, const std::array<double, kLegJoints>& q) const {
  for (int i = 0; i < kLegJoints; ++i) d->ctrl[leg_act_[i]] = q[i];
}

void LocoBody::set_upper_targets(mjData* d, const std::array<double, kUpperJoints>& q) const {
  for (int i = 0; i < kUpperJoints; ++i) d->ctrl[upper_act_[i]] = q[i];
}

void LocoBody::set_grippers(mjData* d, const std::array<double, kGrippers>& open) const {
  for (int i = 0; i < kGrippers; ++i) {
    d->ctrl[gripper_act_[i]] = std::clamp(open[i], 0.0, 1.0) * kFingerOpenM;
  }
}

void LocoBody::place_standing(mjData* d, double x, double y, double yaw) const {
  mjtNum* q = d->qpos + base_qpos_;
  q[0] = x;
  q[1] = y;
  q[2] = kStandHeightM + 0.005;
  q[3] = std::cos(yaw / 2);
  q[4] = q[5] = 0.0;
  q[6] = std::sin(yaw / 2);
  for (int k = 0; k < 6; ++k) d->qvel[base_qvel_ + k] = 0.0;
  for (int i = 0; i < kLegJoints; ++i) {
    d->qpos[leg_qpos_[i]] = default_leg_pose()[i];
    d->qvel[leg_qvel_[i]] = 0.0;
  }
  for (int i = 0; i < kUpperJoints; ++i) d->qpos[upper_qpos_[i]] = default_upper_pose()[i];
  for (int g = 0; g < kGrippers; ++g) {
    d->qpos[finger_qpos_[g]] = kFingerOpenM;
    d->qpos[finger_qpos2_[g]] = kFingerOpenM;
  }
  set_leg_targets(d, default_leg_pose());
  set_upper_targets(d, default_upper_pose());
  set_grippers(d, {1.0, 1.0});
}

bool LocoBody::fallen(const mjModel*, const mjData* d) const {
  const BaseState b = base(d);
  if (b.z < kFallHeightM || b.gravity[2] > -0.5) return true;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const int other = con.geom1 == floor_ ? con.geom2 : con.geom2 == floor_ ? con.geom1 : -1;
    if (other == base_geom_ || other == torso_geom_ || other == head_geom_) return true;
  }
  return false;
}

}  // namespace vla::sim::loco
