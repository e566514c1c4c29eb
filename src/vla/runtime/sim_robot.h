// SimRobot: a simulated world (sim/world.h) as a Robot, one control period per apply(), in the
// world's first (continuous) action interface: the nav base takes body twists [v m/s, omega
// rad/s], the tabletop arm joint-position targets [q_1..q_6 rad, gripper s].
//
// The world steps without rendering (EnvOptions::render = false, fast) at control_hz (default
// 50); observe() renders the world's cameras on demand. Text commands (seed 001's JSON, worlds
// with a CommandRunner) run one control period at a time, so they can be paced, watched and
// aborted; the episode budget counts control periods (max_steps). A command "move 0" means the
// policy considers itself arrived: the episode ends there.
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

namespace vla::sim {
class Env;
class World;
}  // namespace vla::sim

namespace vla::runtime {

struct SimRobotConfig {
  int image_width = 128;  // every camera
  int image_height = 128;
  double control_hz = 50.0;  // physics_hz must be a whole multiple
  double physics_hz = 0.0;   // 0 = the world's default (nav 200, tabletop 500)
  int max_steps = 3000;      // control periods per episode (60 s at 50 Hz)
  double jerk_limit = 20.0;  // safety limit on the twist's second derivative (m/s³, rad/s³)
  double workspace_margin_m = 0.0;  // workspace = the episode room shrunk by this
  // Optional cameras of the world to render too (tabletop: wrist); the world's others always.
  std::vector<std::string> extra_cameras;
  // A speech bank directory for worlds that hear (sim::EnvOptions::speech_bank): play_sound
  // ("speech") then plays its utterances; "" = speech is refused, saying a bank is needed.
  std::string speech_bank;
  // Worlds walked by a learned low-level controller (sim::EnvOptions::controller; loco): its
  // actor.safetensors, from `vla train --task loco --recipe lmo`. "" = none (loco then refuses
  // its command interface, saying how to train one).
  std::string controller;

  template <class V>
  void visit(V& v) {
    v("image_width", image_width);
    v("image_height", image_height);
    v("control_hz", control_hz);
    v("physics_hz", physics_hz);
    v("max_steps", max_steps);
    v("jerk_limit", jerk_limit);
    v("workspace_margin_m", workspace_margin_m);
    v("extra_cameras", extra_cameras);
    v("speech_bank", speech_bank);
    v("controller", controller);
  }
  void validate() const;  // throws kBadConfig naming the field
};

class SimRobot : public Robot {
 public:
  // Resets to episode (seed, target) at once; target "" = the world's default target.
  SimRobot(const sim::World& world, SimRobotConfig config = SimRobotConfig{},
           std::uint64_t seed = 0, const std::string& target = "");
  // The registry's default world (its first).
  explicit SimRobot(SimRobotConfig config = SimRobotConfig{}, std::uint64_t seed = 0,
                    const std::string& target = "");
  ~SimRobot() override;

  Observation observe() override;
  void apply(const std::vector<double>& action) override;
  CommandOutcome execute_command(const std::string& json, const CommandTick& tick) override;
  void stop() override;
  RobotStatus status() const override;
  void reset(std::uint64_t seed, const std::string& target) override;
  nlohmann::json scene() const override;
  ActionLimits limits() const override;
  std::vector<double> hold_action() const override;
  double control_period_s() const override { return 1.0 / config_.control_hz; }
  bool simulated() const override { return true; }
  AudioClip audio() const override;  // the env's microphone window now
  void play_sound(const std::string& kind, double gain) override;  // sim::Env::inject_sound
  std::vector<std::array<double, 3>> predicted_path(const std::vector<std::vector<double>>& rows,
                                                    double dt_s) const override;

  // The world's picture of the scene (nav: the top-down map), `pixels_per_metre` scale; empty
  // when the world has none.
  Image map_image(double pixels_per_metre = 30.0) const;
  std::string task_instruction() const;  // the world's sampled instruction
  const SimRobotConfig& config() const { return config_; }
  const sim::World& world() const { return world_; }

 private:
  void step_locked(const std::vector<double>& action);
  RobotStatus status_locked() const;

  const sim::World& world_;
  SimRobotConfig config_;
  mutable std::mutex mutex_;
  std::unique_ptr<sim::Env> env_;
  std::uint64_t seed_ = 0;
  bool collision_ = false;
  bool done_ = false;
  bool success_ = false;
  bool policy_stopped_ = false;
};

}  // namespace vla::runtime
