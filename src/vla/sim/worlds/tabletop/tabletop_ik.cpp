#include "vla/sim/worlds/tabletop/tabletop_ik.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "vla/sim/worlds/tabletop/tabletop_model.h"

namespace vla::sim::tabletop {

std::array<double, 9> top_down(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  // The fingers close along tool y = (c, s, 0); tool z points down; tool x = y × z.
  const double y[3] = {c, s, 0.0};
  const double z[3] = {0.0, 0.0, -1.0};
  const double x[3] = {y[1] * z[2] - y[2] * z[1], y[2] * z[0] - y[0] * z[2],
                       y[0] * z[1] - y[1] * z[0]};
  return {x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]};
}

std::array<double, 3> rotation_error(const std::array<double, 9>& from,
                                     const std::array<double, 9>& to) {
  mjtNum qa[4], qb[4], local[3];
  mju_mat2Quat(qa, to.data());
  mju_mat2Quat(qb, from.data());
  mju_subQuat(local, qa, qb);  // in `from`'s frame: from * exp(local) = to
  std::array<double, 3> world{};
  for (int i = 0; i < 3; ++i) {
    world[i] = from[3 * i] * local[0] + from[3 * i + 1] * local[1] + from[3 * i + 2] * local[2];
  }
  return world;
}

ArmIk::ArmIk(std::shared_ptr<const Model> model)
    : model_(std::move(model)), data_(std::make_unique<Data>(model_)) {
  const mjModel* m = model_->get();
  for (int i = 0; i < kArmJoints; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, arm_spec().names[static_cast<std::size_t>(i)]);
    qpos_[static_cast<std::size_t>(i)] = m->jnt_qposadr[j];
    dof_[static_cast<std::size_t>(i)] = m->jnt_dofadr[j];
  }
  site_ = mj_name2id(m, mjOBJ_SITE, kTcpSite);
}

ArmIk::~ArmIk() = default;

Pose ArmIk::forward(const JointVector& q) const {
  const mjModel* m = model_->get();
  mjData* d = data_->get();
  for (int i = 0; i < kArmJoints; ++i) d->qpos[qpos_[i]] = q[i];
  mj_kinematics(m, d);
  Pose p;
  std::copy(d->site_xpos + 3 * site_, d->site_xpos + 3 * site_ + 3, p.pos.begin());
  std::copy(d->site_xmat + 9 * site_, d->site_xmat + 9 * site_ + 9, p.mat.begin());
  return p;
}

IkResult ArmIk::solve(const Pose& target, const JointVector& seed, const IkOptions& options) const {
  const mjModel* m = model_->get();
  mjData* d = data_->get();
  const ArmSpec& arm = arm_spec();
  IkResult result;
  result.q = seed;
  for (int i = 0; i < kArmJoints; ++i)
    result.q[i] = std::clamp(seed[i], arm.lower[i], arm.upper[i]);
  std::vector<mjtNum> jacp(3 * m->nv), jacr(3 * m->nv);
  const double w = options.rotation_weight;
  for (int it = 0; it <= options.max_iterations; ++it) {
    for (int i = 0; i < kArmJoints; ++i) d->qpos[qpos_[i]] = result.q[i];
    mj_kinematics(m, d);
    mj_comPos(m, d);
    std::array<double, 9> current;
    std::copy(d->site_xmat + 9 * site_, d->site_xmat + 9 * site_ + 9, current.begin());
    double e[6];
    for (int k = 0; k < 3; ++k) e[k] = target.pos[k] - d->site_xpos[3 * site_ + k];
    const auto rot = rotation_error(current, target.mat);
    for (int k = 0; k < 3; ++k) e[3 + k] = w * rot[k];
    result.position_error_m = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    result.rotation_error_rad = std::sqrt(rot[0] * rot[0] + rot[1] * rot[1] + rot[2] * rot[2]);
    result.iterations = it;
    if (result.position_error_m < options.position_tol_m &&
        result.rotation_error_rad < options.rotation_tol_rad) {
      result.converged = true;
      break;
    }
    if (it == options.max_iterations) break;
    mj_jacSite(m, d, jacp.data(), jacr.data(), site_);
    double J[6][kArmJoints];
    for (int i = 0; i < kArmJoints; ++i) {
      for (int k = 0; k < 3; ++k) {
        J[k][i] = jacp[k * m->nv + dof_[i]];
        J[3 + k][i] = w * jacr[k * m->nv + dof_[i]];
      }
    }
    // (J Jᵀ + λ² I) y = e, then Δq = Jᵀ y.
    mjtNum A[36], y[6];
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) {
        double s = 0;
        for (int i = 0; i < kArmJoints; ++i) s += J[r][i] * J[c][i];
        A[6 * r + c] = s + (r == c ? options.damping * options.damping : 0.0);
      }
    }
    mju_cholFactor(A, 6, 1e-12);
    mju_cholSolve(y, A, e, 6);
    double dq[kArmJoints], largest = 0;
    for (int i = 0; i < kArmJoints; ++i) {
      dq[i] = 0;
      for (int r = 0; r < 6; ++r) dq[i] += J[r][i] * y[r];
      largest = std::max(largest, std::abs(dq[i]));
    }
    const double scale = largest > options.max_step_rad ? options.max_step_rad / largest : 1.0;
    for (int i = 0; i < kArmJoints; ++i) {
      result.q[i] = std::clamp(result.q[i] + scale * dq[i], arm.lower[i], arm.upper[i]);
    }
  }
  return result;
}

Pose offset_pose(const Pose& now, const std::array<double, 3>& dp,
                 const std::array<double, 3>& dr) {
  Pose goal = now;
  for (int k = 0; k < 3; ++k) goal.pos[k] += dp[k];
  const double angle = std::sqrt(dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]);
  if (angle > 0) {
    mjtNum axis[3] = {dr[0] / angle, dr[1] / angle, dr[2] / angle}, qd[4], qn[4], qg[4];
    mju_axisAngle2Quat(qd, axis, angle);
    mju_mat2Quat(qn, now.mat.data());
    mju_mulQuat(qg, qd, qn);
    mju_quat2Mat(goal.mat.data(), qg);
  }
  return goal;
}

}  // namespace vla::sim::tabletop
