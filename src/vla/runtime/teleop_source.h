// TeleopSource: an operator as an ActionSource. The browser (serve/teleop_routes.h) posts the
// operator's latest command; the executor asks this source for chunks like it asks a policy, so
// every command goes through the same scheduler and safety layer (clamps, e-stop, collision
// latch) as a policy's actions, and the session's recorder logs what reached the robot.
//
// The command is given in the world's teleop space (command_space()): its first interface when
// that is a rate (nav: body twist [v m/s, omega rad/s]); the end-effector delta per control
// period [dx dy dz m, drx dry drz rad, gripper] for worlds whose first interface is joint
// positions but which offer an ee_delta converter (tabletop) — the source turns it into joint
// targets from the observed state through sim::World::make_action_converter, so nothing here
// knows a particular world. Values outside the space's bounds are refused, not clamped: a
// keyboard mapping that overshoots is a bug worth hearing about.
//
// Converted commands continue the previous chunk's targets rather than restarting from the
// measured joints: a chunk asked for while the previous one runs starts where that one stood at
// this moment, so the hand moves exactly one delta per control period whatever the refresh rate
// and the servo's lag (restarting from the lagging measurement would add the lag to every
// chunk). A chain more than kMaxTargetLeadRad ahead of the measured joints (the arm is blocked),
// or a gap longer than a chunk, restarts it from the measurement.
//
// Dead man: a command counts for deadman_s after it arrived. A chunk's rows after that moment
// are the still command (zeros; the gripper keeps its last value, so letting go of the keys
// never drops what the arm holds), so the robot stops within deadman_s of the operator's last
// command even when the browser hangs, without waiting for the safety layer's stale timeout.
// Thread-safe: command() from HTTP handlers while the executor calls infer().
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/runtime/action_source.h"

namespace vla::sim {
class ActionConverter;
class World;
struct ActionSpace;
}  // namespace vla::sim

namespace vla::runtime {

class SessionRecorder;

// Converted targets may lead the measured joints by this much before the chain restarts.
inline constexpr double kMaxTargetLeadRad = 0.25;

struct TeleopConfig {
  double deadman_s = 0.3;  // a command older than this is no command
  int horizon = 10;        // rows per chunk
  double dt_s = 0.02;      // row spacing: the control period (50 Hz)
  void validate() const;   // throws kBadConfig naming the field
};

struct TeleopStatus {
  std::string interface;           // the command space's ("twist", "ee_delta")
  std::vector<std::string> names;  // per value
  std::vector<double> min, max;    // bounds a command must keep
  std::vector<double> command;     // the latest accepted command
  double command_age_s = -1.0;     // seconds since it arrived; -1 before the first
  bool active = false;             // it is younger than deadman_s
  double deadman_s = 0.0;
  std::int64_t commands = 0;  // accepted since start
  std::int64_t rejected = 0;  // refused (size, non-finite, out of range)
};
nlohmann::json to_json(const TeleopStatus& status);

class TeleopSource : public ActionSource {
 public:
  using Clock = std::function<double()>;  // seconds, monotonic
  // `clock` defaults to the steady clock (tests inject their own).
  TeleopSource(const sim::World& world, TeleopConfig config = TeleopConfig{}, Clock clock = {});
  ~TeleopSource() override;

  // Validates and stores the operator's command (size, finite, within command_space()'s
  // bounds); throws vla::Error (invalid argument) saying which value is wrong, leaving the
  // previous command in place.
  void command(const std::vector<double>& values);
  // Forgets the command at once (the page's stop / blur): the next chunk is still.
  void release();
  const sim::ActionSpace& command_space() const;
  TeleopStatus status() const;
  // The recorder the operator's page controls (set once by `vla serve --teleop`, before the
  // server starts); null when there is none. It records the session's ticks, not this source:
  // the source only makes it reachable from the teleop endpoints.
  void set_recorder(std::shared_ptr<SessionRecorder> recorder) { recorder_ = std::move(recorder); }
  std::shared_ptr<SessionRecorder> recorder() const { return recorder_; }

  ActionSourceInfo info() const override;
  ActionReply infer(const ActionRequest& request) override;

 private:
  std::vector<double> still_command_locked() const;
  // The state converted commands start from: the measurement, or where the previous chunk's
  // targets stood one period before `now`.
  std::vector<double> chain_base_locked(const std::vector<double>& measured, double now) const;

  const sim::World& world_;
  TeleopConfig config_;
  Clock clock_;
  const sim::ActionSpace* space_ = nullptr;  // the command space, in world_'s features
  int action_dim_ = 0;                       // the first interface's
  std::shared_ptr<SessionRecorder> recorder_;

  mutable std::mutex mutex_;
  std::unique_ptr<sim::ActionConverter> converter_;  // null when commands are first-interface
  std::vector<double> command_;
  double command_s_ = -1e300;
  std::int64_t commands_ = 0, rejected_ = 0;
  std::vector<std::vector<double>> chain_rows_;  // the last converted chunk
  std::vector<double> chain_base_;               // and the state it started from
  double chain_start_s_ = 0.0;
};

}  // namespace vla::runtime
