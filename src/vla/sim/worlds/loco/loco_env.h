// LocoEnv: one loco episode — a room, the props of its task, the robot, its head camera — and
// the two ways to drive it:
//  - loco_command at 10 Hz (default): the seed's discrete command [forward, lateral, yaw flags,
//    stance height] plus the upper body's joint targets and two grippers; a trained low-level
//    controller (EnvOptions::controller) walks the legs at 50 Hz inside each step;
//  - joint_position at 50 Hz: targets for all 20 joints and the two grippers, no controller.
// Physics at 250 Hz. The episode fails when the robot falls (loco_body.h).
#pragma once

#include <memory>
#include <optional>

#include "vla/sim/model.h"
#include "vla/sim/renderer.h"
#include "vla/sim/world.h"
#include "vla/sim/worlds/loco/loco_controller.h"
#include "vla/sim/worlds/loco/loco_layout.h"
#include "vla/sim/worlds/loco/loco_progress.h"

namespace vla::sim::loco {

constexpr int kCommandValues = 4 + kUpperJoints + kGrippers;         // 14
constexpr int kJointValues = kLegJoints + kUpperJoints + kGrippers;  // 22
constexpr int kDefaultImage = 128;

// Observation::state names: upper-body joints, grippers, then the base's height and velocities.
const std::vector<std::string>& state_names();

class LocoEnv : public Env {
 public:
  // Throws vla::Error: invalid argument for an unknown setting or a control rate that does not
  // divide the physics; bad file for a controller file that does not load.
  explicit LocoEnv(const EnvOptions& options);
  ~LocoEnv() override;

  Observation reset(std::uint64_t seed, const TaskSpec& task) override;
  StepResult step(const Action& action) override;
  Observation observe() override;
  Image render_camera(const std::string& camera, int width, int height) override;

  const TaskSpec& task() const override { return task_; }
  int steps() const override { return steps_; }
  bool success() const override { return progress_ && progress_->success(); }
  double physics_hz() const override { return 250.0; }
  double control_hz() const override { return control_hz_; }

  const LocoScene& scene() const { return scene_; }
  const TaskProgress& progress() const { return *progress_; }
  const LocoBody& body() const { return *body_; }
  const mjData* data() const { return data_->get(); }
  bool fallen() const { return fallen_; }
  // Where a prop of the scene is now (x, y, z of its body; fixed props: where they stand).
  std::array<double, 3> prop_position(const Prop& prop) const;
  // Puts a movable prop (bag, box, cart) at (x, y, z), upright and at rest, without stepping:
  // tests of the scoring rules, scripted resets. Throws vla::Error (invalid argument) for a
  // prop that is not movable or not in the scene.
  void move_prop(const std::string& name, double x, double y, double z);
  // The action of the episode's interface that holds the robot where it stands.
  std::vector<double> hold_action() const;

 private:
  StepResult rejected(const std::string& reason);
  std::optional<std::string> apply_command(const std::vector<double>& v, bool& clamped);
  std::optional<std::string> apply_joints(const std::vector<double>& v, bool& clamped);
  void controller_period(const LocoCommand& command);

  EnvOptions options_;
  int width_, height_;
  double control_hz_ = 10.0;
  std::optional<GaitController> controller_;
  TaskSpec task_;
  LocoScene scene_;
  std::shared_ptr<Model> model_;
  std::unique_ptr<Data> data_;
  std::unique_ptr<LocoBody> body_;
  std::unique_ptr<TaskProgress> progress_;
  std::unique_ptr<Renderer> renderer_;
  GaitAction previous_{};
  double stance_m_ = kStandHeightM;  // the last commanded stance
  double clock_s_ = 0.0;
  int steps_ = 0, budget_ = 0;
  bool done_ = false, fallen_ = false;
};

}  // namespace vla::sim::loco
