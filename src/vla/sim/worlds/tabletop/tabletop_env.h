// TabletopEnv: the seed-000/002/003 manipulation world — a 6-DoF desktop arm with a parallel
// gripper at a table with cubes, cylinders, a tape roll, a sponge, a bin and a bowl.
//
// reset(seed, task): task.target names the task family ("pick_place", "attribute",
// "relational", "two_step", "context", "bell"; empty = "pick_place"); the scene, its look, the
// task and (bell family) the sound track all derive from the seed. The model is compiled from
// the scene at every reset (tabletop_model.h).
//
// Control: per step (control_hz, default 10 Hz) an action in one of the arm interfaces of
// env.h; the resulting joint target is reached by a PD with gravity/Coriolis compensation at
// the physics rate (500 Hz), the set-point moving linearly from the previous target to the new
// one over the control period. The gripper is a position servo with a 12 N force limit per
// finger. Observation: images "overhead", "front" (+ "wrist" if enabled), state = [q_1..q_6
// (rad), gripper opening (m)], audio = the last 1 s of the microphone (bell family only).
//
// Bad actions: wrong size or any non-finite value → rejected (info.rejected, info.reason; the
// world does not change, one step of the budget is used). Targets beyond the joint limits, a
// gripper command outside [0, 1], or a target further than max_target_step_rad from the
// measured joints (or an end-effector step beyond its caps) → clamped, info.clamped = true.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "vla/core/observation.h"
#include "vla/sim/env.h"
#include "vla/sim/model.h"
#include "vla/sim/renderer.h"
#include "vla/sim/worlds/tabletop/tabletop_ik.h"
#include "vla/sim/worlds/tabletop/tabletop_scene.h"
#include "vla/sim/worlds/tabletop/tabletop_success.h"

namespace vla::sim::tabletop {

struct TabletopConfig {
  int image_width = 128;
  int image_height = 128;
  bool render = true;         // false: no images (fast expert rollouts)
  bool wrist_camera = false;  // adds images["wrist"]
  double physics_hz = 500.0;  // a whole multiple of control_hz
  double control_hz = 10.0;   // 10..50
  std::array<double, kArmJoints> kp = {120, 200, 150, 40, 30, 15};  // N·m/rad
  std::array<double, kArmJoints> kd = {6, 10, 5, 1.5, 1.5, 1.0};    // N·m·s/rad
  double max_target_step_rad = 0.6;  // a target further from the measured joint is clamped
  double max_ee_step_m = 0.05;       // end-effector interface caps per step
  double max_ee_step_rad = 0.4;
  double max_episode_s = 40.0;        // truncation
  double stay_s = 8.0;                // a "stay" task succeeds after this long without moving
  double bell_episode_s = 24.0;       // bell family: sound timeline; negatives last this long
  double still_tolerance_rad = 0.05;  // "did not move": every joint within this of its start
  float audio_noise_level = 0.01f;
  std::string speech_bank;             // EnvOptions::speech_bank: speech sounds play its utterances
  bool held_out_instructions = false;  // the default for resets (TaskSpec can also ask)
  int graspables = 0;  // graspable objects per scene (keep_graspables); 0 = the full scene
  // A diagnostic, not a deployable policy input: 1 appends where the first active step's
  // object and target are (privileged_state_values) to Observation::state, so a policy trained
  // on it tells whether failures come from seeing the objects or from acting on them.
  int privileged_state = 0;

  void validate() const;  // throws vla::Error (bad config) naming the field
};

class TabletopEnv : public Env {
 public:
  explicit TabletopEnv(const TabletopConfig& config = TabletopConfig{});
  ~TabletopEnv() override;

  Observation reset(std::uint64_t seed, const TaskSpec& task) override;
  // Runs an explicit task in the seed's scene (tests, custom tasks); object names must exist.
  Observation reset(std::uint64_t seed, const TabletopTask& task,
                    ActionInterface interface = ActionInterface::kJointPosition);
  StepResult step(const Action& action) override;
  const TaskSpec& task() const override { return spec_; }
  double physics_hz() const override { return config_.physics_hz; }
  double control_hz() const override { return config_.control_hz; }

  const TabletopConfig& config() const { return config_; }
  std::shared_ptr<const Model> model() const { return model_; }
  const TabletopScene& scene() const { return scene_; }
  const TabletopTask& tabletop_task() const { return task_; }
  // The steps this episode must do: the task's, or {stay} in a negative bell episode.
  const std::vector<TaskStep>& active_steps() const { return active_steps_; }
  std::uint64_t seed() const { return seed_; }

  // Privileged state for experts, labels and tests.
  JointVector joint_positions() const;
  JointVector joint_velocities() const;  // rad/s
  double gripper_opening() const;        // m
  double gripper_command() const;        // the last applied s in [0, 1] (1 = fully open)
  // The arm's joint origins from the base to the grasp point (world, m), for scene drawings.
  std::vector<std::array<double, 3>> arm_points() const;
  JointVector home() const { return home_; }
  Pose tcp_pose() const;
  ObjectState object_state(const std::string& name) const;
  // The privileged_state setting's extra state: the first active step's object centre (x, y,
  // z, m), its yaw as (cos, sin), and its target's centre (zeros without object or target).
  static constexpr int kPrivilegedStateDim = 8;
  // The first active step's progress over the episode so far (its object; push and stay
  // steps have no grasp): how close the grasp point came to the object's centre, and how far
  // the object rose above its start while the gripper touched it.
  struct Progress {
    double closest_m = -1.0;  // < 0: no object to approach
    double lift_m = 0.0;
  };
  const Progress& progress() const { return progress_; }
  std::vector<double> privileged_state_values() const;
  bool gripper_touches(const std::string& name) const;
  bool step_holds(std::size_t step) const;  // the step's detector, now
  // Per active step: completed (steps complete in order).
  const std::vector<bool>& steps_done() const { return step_done_; }
  bool success() const override { return success_; }
  double time_s() const;
  int steps() const override { return steps_; }
  const ArmIk& ik() const { return *ik_; }
  // Bell family: whether this episode's track has a bell, and when it starts (else -1).
  bool bell_episode() const { return bell_time_s_ >= 0; }
  double bell_time_s() const { return bell_time_s_; }

  // The action in each interface that gives the same joint target as `target` from the current
  // state: [Δq, s] and [Δp, Δr, s] (see env.h). `s` is the gripper command in [0, 1].
  std::vector<double> joint_delta_action(const JointVector& target, double s) const;
  std::vector<double> ee_delta_action(const JointVector& target, double s) const;

  Observation observe() override;
  Image render_camera(const std::string& camera, int width, int height) override;
  // Bell family only (other families have no microphone: kUnsupported). The sound starts now.
  // An injected bell is this episode's bell when none has rung yet: a negative episode becomes
  // a positive one from now (the task's steps replace the stay), a positive one whose bell is
  // still ahead takes the earlier onset.
  void inject_sound(const std::string& kind, double gain) override;
  // The whole sound track from 0 to now (empty outside the bell family), for WAV export.
  AudioClip episode_audio() const;

 private:
  struct Ids;
  struct Sound;
  Observation start_episode(std::uint64_t seed, TabletopTask task, ActionInterface interface);
  void build_world(std::uint64_t seed);
  void plan_sound(std::uint64_t seed);
  void physics_step(const JointVector& q_set, const JointVector& qd_set, double finger);
  StepResult finish_step(bool clamped);

  TabletopConfig config_;
  TaskSpec spec_;
  TabletopScene scene_;
  TabletopTask task_;
  std::vector<TaskStep> active_steps_;
  std::shared_ptr<Model> model_;
  std::unique_ptr<Data> data_;
  std::unique_ptr<ArmIk> ik_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<Renderer> extra_renderer_;
  std::unique_ptr<Ids> ids_;
  std::unique_ptr<Sound> sound_;
  JointVector home_{};
  JointVector start_q_{};
  JointVector target_{};  // the current joint set-point
  double finger_target_ = 0.04;
  std::vector<std::array<double, 3>> start_pos_;  // per scene object
  std::vector<bool> step_done_;
  std::uint64_t seed_ = 0;
  double bell_time_s_ = -1.0;
  int substeps_ = 50;
  int steps_ = 0;
  int max_steps_ = 0;
  bool moved_ = false;
  Progress progress_;
  void track_progress();
  bool success_ = false;
  bool done_ = false;
};

// The TabletopEnv behind an Env that the tabletop world made (an internal error for any other).
const TabletopEnv& as_tabletop(const Env& env);

}  // namespace vla::sim::tabletop
