// The tabletop world's scripted expert: executes the env's active task steps from privileged
// state with top-down grasps.
//
// Each step becomes a sequence of Cartesian moves of the grasp point — pick: approach above
// the object, descend, close, lift (then a grasp check: the object rose with the gripper
// touching it, else open and retry, at most 3 attempts); place: carry above the container or
// stack base, lower, open, retreat (a container that gets two objects takes each in its own
// half, across the bearing, a cube's faces turned parallel to the split); push: above the start
// point behind the object, descend, slide along push_dir by push_m + 3.5 cm, rise; stay: hold the
// home pose. A move is a straight line with minimum-jerk timing (orientation slerped), turned into
// joint targets at every control tick by the damped-least-squares IK seeded with the previous
// target, so the joint trajectories are smooth. Bell episodes: hold still until the bell starts
// (the expert hears the ground-truth track) plus a reaction time, then act.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "vla/sim/worlds/tabletop/tabletop_env.h"

namespace vla::sim::tabletop {

struct ExpertOptions {
  double speed_mps = 0.3;        // free moves
  double slow_speed_mps = 0.12;  // descents, lowering, lifting
  double push_speed_mps = 0.08;  // pushing
  double turn_speed_rps = 1.5;   // tool yaw while moving
  double carry_height_m = 0.2;   // grasp point height when moving between places
  double grip_s = 0.7;           // closing time
  double release_s = 0.5;        // opening time
  double bell_reaction_s = 0.5;  // after the bell starts
  // false: bell episodes ignore the bell — the task's own steps at once, in negatives too (the
  // impatient policy of the bell suite's tests, and what a bell detector hands over to).
  bool wait_for_bell = true;
  int max_grasp_attempts = 3;
};

struct ExpertAction {
  JointVector target{};                        // joint-position targets (rad)
  double gripper = 1.0;                        // s in [0, 1], 1 = fully open
  std::vector<double> joint_position() const;  // [q*, s]
};

class TabletopExpert {
 public:
  explicit TabletopExpert(const ExpertOptions& options = ExpertOptions{});

  // Call after env.reset() (or at any later time: it plans from the current pose); plans from
  // the env's active steps (wait_for_bell false: the task's steps).
  void reset(const TabletopEnv& env);
  // The next action for the env's current state.
  ExpertAction act(const TabletopEnv& env);
  // True once every step's moves have been issued (the expert then holds its last pose).
  bool finished() const { return phase_ >= phases_.size(); }
  int grasp_failures() const { return grasp_failures_; }

 private:
  enum class Move {
    kWait,
    kApproach,
    kDescend,
    kClose,
    kLift,
    kCarry,
    kLower,
    kOpen,
    kRetreat,
    kPreshove,
    kShoveDown,
    kShove,
    kShoveUp
  };
  struct Phase {
    Move move;
    std::size_t step;
  };
  void begin_phase(const TabletopEnv& env);
  void plan_step(std::size_t step, std::size_t insert_at);
  Pose goal_for(const Phase& phase, const TabletopEnv& env);
  // Where (and at which tool yaw) step `step` lets go of its object: drop_xy_, drop_yaw_.
  void plan_drop(std::size_t step, const TabletopEnv& env);

  ExpertOptions options_;
  std::vector<TaskStep> steps_;
  std::vector<Phase> phases_;
  std::size_t phase_ = 0;
  bool phase_started_ = false;
  int tick_ = 0, ticks_ = 1;
  Pose from_, to_, last_goal_;
  double grip_from_ = 1.0, grip_to_ = 1.0, gripper_ = 1.0;
  JointVector seed_{};
  double grasp_yaw_ = 0.0;
  std::array<double, 2> drop_xy_{};  // release point over the container or base (world, m)
  double drop_yaw_ = 0.0;
  double grasp_offset_ = 0.0;  // grasp point height above the held object's bottom
  double lift_start_z_ = 0.0;
  double wait_until_s_ = -1.0;
  int attempts_ = 0;
  int grasp_failures_ = 0;
  double control_dt_ = 0.1;
};

}  // namespace vla::sim::tabletop
