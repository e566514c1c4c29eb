// Inverse kinematics for the tabletop arm: damped least squares on MuJoCo's site Jacobian
// (mj_jacSite) of the grasp point, position and orientation together (6 equations, 6 joints).
//
// The solver keeps its own mjData, so solving never disturbs the env's state. Each iteration:
// forward kinematics at q, error e = [p* − p, rotation vector from R to R*] (world frame),
// Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e, the step capped at max_step_rad, q clamped to the joint limits.
// Seeding from the current joints keeps consecutive solutions on one branch (smooth paths).
#pragma once

#include <array>
#include <memory>

#include "vla/sim/model.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"

namespace vla::sim::tabletop {

using JointVector = std::array<double, kArmJoints>;

// A pose of the grasp point: position (m, world) and rotation matrix (row-major, columns are
// the tool axes in world coordinates, as mjData::site_xmat).
struct Pose {
  std::array<double, 3> pos = {0, 0, 0};
  std::array<double, 9> mat = {1, 0, 0, 0, 1, 0, 0, 0, 1};
};

// The top-down grasp orientation: tool z (approach) pointing down, the fingers closing along
// the horizontal direction at `yaw` (radians from +x). With the arm panned to bearing φ and no
// tool roll, the fingers close along φ + π/2.
std::array<double, 9> top_down(double yaw);

struct IkOptions {
  int max_iterations = 100;
  double damping = 0.02;         // λ
  double max_step_rad = 0.25;    // per iteration
  double position_tol_m = 2e-4;  // converged when both errors are under these
  double rotation_tol_rad = 2e-3;
  double rotation_weight = 0.3;  // metres per radian: how much orientation error counts
};

struct IkResult {
  JointVector q{};
  bool converged = false;
  double position_error_m = 0.0;
  double rotation_error_rad = 0.0;
  int iterations = 0;
};

class ArmIk {
 public:
  explicit ArmIk(std::shared_ptr<const Model> model);
  ~ArmIk();

  IkResult solve(const Pose& target, const JointVector& seed,
                 const IkOptions& options = IkOptions{}) const;
  // Forward kinematics of the grasp point.
  Pose forward(const JointVector& q) const;

 private:
  std::shared_ptr<const Model> model_;
  std::unique_ptr<Data> data_;  // scratch (mutable through the pointer: solve() is logically const)
  std::array<int, kArmJoints> qpos_{};
  std::array<int, kArmJoints> dof_{};
  int site_ = -1;
};

// The ee_delta interface's goal: `now` moved by `dp` (metres) and turned by the rotation vector
// `dr` (radians, world frame, applied before the current orientation). Shared by the env and
// the world's ActionConverter so both read an end-effector delta the same way.
Pose offset_pose(const Pose& now, const std::array<double, 3>& dp, const std::array<double, 3>& dr);

// Rotation vector (axis × angle, world frame) that turns `from` into `to`.
std::array<double, 3> rotation_error(const std::array<double, 9>& from,
                                     const std::array<double, 9>& to);

}  // namespace vla::sim::tabletop
