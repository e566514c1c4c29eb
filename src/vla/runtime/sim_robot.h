// SimRobot: the nav world (sim/worlds/nav) as a Robot — a differential-drive base taking body
// twists [v m/s, omega rad/s], one control period per apply().
//
// The world steps without rendering (NavConfig::render = false, fast) at control_hz (default
// 50, physics 200 Hz); observe() renders the front camera on demand. JSON commands run through
// the drive controller (sim/drive_controller.h) one control period at a time, so they can be
// paced, watched and aborted; the world itself always uses the twist interface, with the
// episode budget in control periods (max_steps). A command "move 0" means the policy considers
// itself arrived: the episode ends there.
// Collision: a contact during a period halts the drive (the world does) and is reported in
// status().collision until the next apply. Thread-safe (one mutex around the world).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/core/image.h"
#include "vla/runtime/robot.h"

namespace vla::sim::nav {
class NavEnv;
}

namespace vla::runtime {

struct SimRobotConfig {
  int image_width = 128;  // front camera
  int image_height = 128;
  double control_hz = 50.0;  // physics 200 Hz must be a whole multiple
  double physics_hz = 200.0;
  int max_steps = 3000;      // control periods per episode (60 s at 50 Hz)
  double jerk_limit = 20.0;  // safety limit on the twist's second derivative (m/s³, rad/s³)
  double workspace_margin_m = 0.0;  // workspace = the episode room shrunk by this

  template <class V>
  void visit(V& v) {
    v("image_width", image_width);
    v("image_height", image_height);
    v("control_hz", control_hz);
    v("physics_hz", physics_hz);
    v("max_steps", max_steps);
    v("jerk_limit", jerk_limit);
    v("workspace_margin_m", workspace_margin_m);
  }
  void validate() const;  // throws kBadConfig naming the field
};

class SimRobot : public Robot {
 public:
  // Resets to episode (seed, target) at once.
  explicit SimRobot(SimRobotConfig config = SimRobotConfig{}, std::uint64_t seed = 0,
                    const std::string& target = "medkit");
  ~SimRobot() override;

  Observation observe() override;
  void apply(const std::vector<double>& action) override;
  CommandOutcome execute_command(const std::string& json, const CommandTick& tick) override;
  void stop() override;
  RobotStatus status() const override;
  void reset(std::uint64_t seed, const std::string& target) override;
  nlohmann::json scene() const override;
  ActionLimits limits() const override;
  std::vector<double> hold_action() const override { return {0.0, 0.0}; }
  double control_period_s() const override { return 1.0 / config_.control_hz; }

  // The top-down map (walls, furniture, targets, robot, path), `pixels_per_metre` scale.
  Image map_image(double pixels_per_metre = 30.0) const;
  std::string task_instruction() const;  // the world's sampled instruction
  const SimRobotConfig& config() const { return config_; }

 private:
  void step_locked(double v, double omega);
  RobotStatus status_locked() const;

  SimRobotConfig config_;
  mutable std::mutex mutex_;
  std::unique_ptr<sim::nav::NavEnv> env_;
  std::uint64_t seed_ = 0;
  bool collision_ = false;
  bool done_ = false;
  bool success_ = false;
  bool policy_stopped_ = false;
};

}  // namespace vla::runtime
