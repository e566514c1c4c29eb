// NavEnv: the seed-001 world — a differential-drive robot in a hospital ward that must find a
// soccer ball, a medical kit or a trash bin from its front camera and an instruction.
//
// Episode layout (all drawn from the reset seed): one of four ward rooms; furniture along its
// walls (a random subset of the pool); robot and goal target in the open middle of the room,
// 1.2–5 m apart; the other two targets present or not, never on the robot–goal line; lighting
// and colours varied slightly. A straight line from robot to goal is therefore always free,
// so the seed's rotate-then-drive expert can always succeed.
//
// The drive is modelled at body level: planar joints (x, y, yaw) with velocity servos enforce
// unicycle kinematics (no sideways motion), and contacts with walls, furniture and targets
// push back. That keeps wheel-slip out of the physics while keeping collisions physical.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vla/core/json_command.h"
#include "vla/core/rng.h"
#include "vla/sim/drive_controller.h"
#include "vla/sim/env.h"
#include "vla/sim/model.h"
#include "vla/sim/renderer.h"
#include "vla/sim/worlds/nav/nav_layout.h"

namespace vla::sim::nav {

struct NavConfig {
  int image_width = 128;  // front camera
  int image_height = 128;
  double fovy_deg = 60.0;
  double physics_hz = 200.0;  // must be a whole multiple of control_hz
  double control_hz = 10.0;
  bool render = true;                 // false: observations carry no images (fast rollouts)
  bool render_depth = true;           // adds images["front_depth"] (8-bit, see kDepthScale)
  double stop_radius_m = 0.41;        // seed 001: move (distance - 0.41); at or under it, stop
  double success_tolerance_m = 0.12;  // success: centred and within stop radius + this
  double centre_band = 0.25;          // fraction of the image width that counts as "centred"
  int max_command_steps = 40;         // episode budget, JSON interface (commands)
  int max_twist_steps = 600;          // episode budget, twist interface (control steps)
  double max_command_s = 30.0;        // a command still running after this is cut off
  DriveLimits drive;
  JsonCommandLimits command_limits;

  // Throws vla::Error (bad config) naming the field.
  void validate() const;
};

// 8-bit depth image: value = round(depth_m * kDepthScale), saturating at 255 (10 m).
inline constexpr double kDepthScale = 25.5;

// Where a target appears in the front camera, from geometry (privileged).
struct TargetView {
  bool present = false;      // in the scene this episode
  bool in_front = false;     // in front of the camera plane
  bool in_image = false;     // projected centre inside the image
  bool occluded = false;     // every sampled point on it is hidden behind something
  bool visible = false;      // in_image && !occluded
  double u = 0.0;            // projected centre, 0 = left edge, 1 = right edge
  double v = 0.0;            // 0 = top, 1 = bottom
  double bearing_rad = 0.0;  // horizontal angle from the camera axis, CCW (left) positive
  double distance_m = 0.0;   // horizontal distance from the camera to the target's surface
};

// Seed-001 label categories.
enum class NavCategory { kNoTarget, kStop, kMoveForward, kRotateLeft, kRotateRight };
std::string to_string(NavCategory category);

// Placement of objects this episode, for maps and tests.
struct PlacedObject {
  std::string name;
  bool present = false;
  double x = 0.0, y = 0.0, yaw = 0.0;
  double half_x = 0.0, half_y = 0.0;  // footprint (boxes); radius in half_x for circles
  bool circle = false;
};

class NavEnv : public Env {
 public:
  explicit NavEnv(const NavConfig& config = NavConfig{});
  ~NavEnv() override;

  Observation reset(std::uint64_t seed, const TaskSpec& task) override;
  StepResult step(const Action& action) override;
  const TaskSpec& task() const override { return task_; }
  double physics_hz() const override { return config_.physics_hz; }
  double control_hz() const override { return config_.control_hz; }

  const NavConfig& config() const { return config_; }
  std::shared_ptr<const Model> model() const { return model_; }

  // Privileged state (experts, dataset labelling, maps, tests).
  Pose2 robot_pose() const;
  TargetView view(const std::string& target) const;
  TargetView goal_view() const { return view(task_.target); }
  NavCategory category(const TargetView& view) const;
  bool success() const override;
  const Room& room() const;
  const std::vector<PlacedObject>& objects() const { return objects_; }
  const std::vector<Pose2>& path() const { return path_; }  // robot pose per control step
  int steps() const override { return steps_; }
  const Twist& drive_setpoint() const { return controller_.setpoint(); }  // state's v, omega

  // Teleports the robot (zero velocity). Returns false, leaving the robot where it was, when
  // the pose is outside the room or in contact with anything.
  bool place_robot(const Pose2& pose);

  Observation observe() override { return observe(nullptr); }
  // Renders the current state; `depth` (may be null) receives metric depth of the front camera.
  Observation observe(DepthImage* depth);
  Image render_camera(const std::string& camera, int width, int height) override;
  const DepthImage& last_depth() const { return depth_; }

 private:
  struct Ids;
  void randomize_appearance(Rng& rng);
  void place_objects(Rng& rng);
  void set_mocap(const std::string& body, double x, double y, double yaw, bool present);
  bool robot_in_contact() const;
  void physics_step(const Twist& twist);
  StepResult finish_step(int control_steps, bool clamped, bool collided);

  NavConfig config_;
  std::shared_ptr<Model> model_;  // a private copy: appearance varies per episode
  std::unique_ptr<Data> data_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<Renderer> extra_renderer_;  // chase views, made on first use
  std::unique_ptr<Ids> ids_;
  std::vector<double> base_mat_rgba_;  // appearance before randomization
  std::vector<double> base_light_diffuse_;
  TaskSpec task_;
  std::size_t room_index_ = 0;
  std::vector<PlacedObject> objects_;
  std::vector<Pose2> path_;
  DriveController controller_;
  DepthImage depth_;
  int substeps_ = 20;
  int steps_ = 0;
  int max_steps_ = 0;
  bool done_ = false;
};

// The front camera sits this far ahead of the robot centre (metres).
inline constexpr double kCameraAhead = 0.195;

// The NavEnv behind an Env that the nav world made (an internal error for any other Env).
const NavEnv& as_nav(const Env& env);

}  // namespace vla::sim::nav
