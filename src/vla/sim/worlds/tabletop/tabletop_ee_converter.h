// The tabletop's ActionConverter from ee_delta to its first interface, joint_position: each
// end-effector delta moves the grasp pose reached so far (offset_pose) and the arm's own IK
// solves it from the previous joints, clamped to the joint limits and to the env's per-step
// target cap, as TabletopEnv::step does for ee_delta actions. The gripper value passes through.
#pragma once

#include <memory>
#include <vector>

#include "vla/sim/world.h"

namespace vla::sim::tabletop {

class TabletopEnv;

class EeDeltaToJoints : public ActionConverter {
 public:
  EeDeltaToJoints();
  ~EeDeltaToJoints() override;
  std::vector<std::vector<double>> convert(const std::vector<std::vector<double>>& actions,
                                           const std::vector<double>& state) override;

 private:
  // A render-free env of the arm: its model and IK (the arm is the same in every scene).
  std::unique_ptr<TabletopEnv> env_;
};

}  // namespace vla::sim::tabletop
