// SafetyLayer: always between the policy and the robot. Every continuous action and every JSON
// command passes through it; it never lets a non-finite value or an out-of-limit action reach
// the robot.
//
// Rules (all per action dimension, ActionLimits from the robot):
//   - NaN/Inf: a chunk with any non-finite value is rejected whole (admit_chunk); a non-finite
//     action at a tick is never applied (the robot stops instead).
//   - value / velocity / acceleration / step limits: the action is clamped to the set of values
//     that satisfy all of them at once, including room to brake before a value bound at the
//     acceleration limit (so the limits stay jointly satisfiable at the next tick). Each
//     binding limit is counted.
//   - stale commands: no fresh chunk for stale_timeout_s (default 0.5 s), or no action queued
//     → stop (the robot decelerates within its own limits) and report; clears itself when a
//     fresh chunk arrives.
//   - e-stop: latches until reset_estop(). Collision, a fall or leaving the workspace latch the
//     same way (reason kept), so nothing moves until a person resets.
//   - reset is not start: reset_estop() releases a latch into "held" — still stopped — and
//     only resume() (the operator's Start) lets actions through again, as with every
//     industrial e-stop.
//   - JSON commands: clamped to the command distance/angle limits; refused while latched/held.
// Every intervention is logged (spdlog: stops at warn, clamps at debug), counted, and kept in
// a ring buffer of the last `recent_capacity` (consecutive repeats of one kind merge into one
// entry with a count). Per episode (begin_episode()) it also keeps one group per kind (count,
// first/last time, last reason) and pins every latching event (e-stops and faults), so a
// flood of clamps never hides an e-stop. Time is passed in (seconds on the caller's monotonic
// clock), so tests are deterministic. Thread-safe: the control thread filters while HTTP
// handlers e-stop.
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "vla/runtime/robot.h"

namespace vla::runtime {

struct SafetyConfig {
  double stale_timeout_s = 0.5;
  int recent_capacity = 64;

  template <class V>
  void visit(V& v) {
    v("stale_timeout_s", stale_timeout_s);
    v("recent_capacity", recent_capacity);
  }
  void validate() const;  // throws kBadConfig naming the field
};

enum class InterventionKind {
  kNonFinite,          // NaN/Inf in a chunk or an action
  kPositionClamp,      // action value bound
  kVelocityClamp,      // rate of change
  kAccelerationClamp,  // second derivative
  kStepClamp,          // max step per tick
  kWorkspace,          // robot outside its workspace (latches)
  kStale,              // no fresh chunk within the timeout, or nothing queued
  kEstop,              // operator e-stop (latches)
  kCollision,          // reported by the robot (latches)
  kFall,               // reported by the robot (latches)
  kCommandClamp,       // JSON command beyond its limits
  kCommandRefused,     // JSON command while latched
};
std::string to_string(InterventionKind kind);  // "position_clamp", "stale", ...
// E-stop, collision, fall, workspace: the kinds that latch (an operator's e-stop or a fault).
bool is_latching(InterventionKind kind);

struct Intervention {
  double time_s = 0.0;  // caller's clock, first occurrence
  double last_s = 0.0;  // last merged repeat
  InterventionKind kind = InterventionKind::kStale;
  std::string reason;
  std::int64_t count = 1;  // consecutive repeats merged into this entry
};

struct SafetyCounters {
  std::int64_t non_finite = 0, position_clamp = 0, velocity_clamp = 0, acceleration_clamp = 0,
               step_clamp = 0, workspace = 0, stale = 0, estop = 0, collision = 0, fall = 0,
               command_clamp = 0, command_refused = 0;
  std::int64_t total() const;
};

// All interventions of one kind in the current episode.
struct InterventionGroup {
  InterventionKind kind = InterventionKind::kStale;
  std::int64_t count = 0;
  double first_s = 0.0, last_s = 0.0;  // caller's clock
  std::string last_reason;
};

struct SafetySnapshot {
  SafetyCounters counters;                // since the layer was built
  SafetyCounters episode_counters;        // since begin_episode()
  std::vector<Intervention> recent;       // oldest first
  std::vector<InterventionGroup> groups;  // this episode, one per kind seen, newest last_s first
  std::vector<Intervention> pinned;       // this episode's latching events, oldest first (bounded)
  double episode_start_s = 0.0;           // caller's clock at begin_episode()
  bool latched = false;                   // e-stop / collision / fall / workspace
  std::string latch_reason;
  std::optional<InterventionKind> latch_kind;  // the first cause while latched
  bool held = false;                           // latch reset, nothing moves until resume()
  bool stale = false;                          // stopped for lack of fresh commands
};

// How recent a clamp must be for the layer to count as intervening, seconds.
inline constexpr double kInterveningWindowS = 1.0;
// Most important first: "latched" | "held" | "stale" | "intervening" (a non-latching
// intervention within kInterveningWindowS of `now_s`) | "ok". `now_s` on the snapshot's clock.
std::string safety_state(const SafetySnapshot& snapshot, double now_s);

// What the control thread does this tick.
struct SafetyDecision {
  bool stop = false;           // call Robot::stop() instead of apply()
  std::vector<double> action;  // to apply when !stop; within every limit
  std::string reason;          // why it stops
};

struct CommandCheck {
  bool allowed = false;
  std::string command;  // the (possibly clamped) canonical command text
  std::string reason;   // why refused or what was clamped
};

class SafetyLayer {
 public:
  // `control_period_s`: the nominal tick; rate limits are per nominal tick, so a late tick
  // never allows a larger change. Throws vla::Error when the limits are invalid.
  SafetyLayer(ActionLimits limits, double control_period_s, SafetyConfig config = SafetyConfig{});

  // New episode or after a stop: rate limits restart from `hold` (Robot::hold_action()) and
  // the stale timer from `now_s`. Keeps the latch (only reset_estop() clears it).
  void restart(const std::vector<double>& hold, double now_s);

  // Chunk admission: false (counted, logged) when any value is non-finite or a row's size is
  // not limits().dim(). `now_s` starts the stale timer afresh when accepted.
  bool admit_chunk(const std::vector<std::vector<double>>& actions, double now_s);
  // Marks a fresh command without a chunk (JSON policies).
  void mark_fresh(double now_s);

  // One control tick. `desired` is the scheduler's action (nullopt: nothing queued).
  SafetyDecision filter(const std::optional<std::vector<double>>& desired,
                        const RobotStatus& status, double now_s);
  // Latches on collision / fall / workspace in `status`; returns true when latched (now or
  // before). filter() calls it; the JSON path calls it after every command period.
  bool check_status(const RobotStatus& status, double now_s);
  // A JSON command about to be executed.
  CommandCheck check_command(const std::string& json, double now_s);

  void estop(const std::string& reason, double now_s);
  // Releases a latch into the held state (still stopped); a no-op when not latched.
  void reset_estop(double now_s);
  // The operator's start: ends the hold (rate limits from the hold action, stale timer from
  // `now_s`); a no-op when not held. False, and nothing changes, while latched.
  bool resume(double now_s);
  bool latched() const;
  bool held() const;
  bool stopped() const;  // latched or held: no action may reach the robot

  // A new episode: per-episode counters, groups and pinned events start empty at `now_s`.
  // The lifetime counters, the ring buffer, the latch and the hold stay.
  void begin_episode(double now_s);

  // New limits (a new episode's workspace); validated like the constructor's.
  void set_limits(ActionLimits limits);

  SafetySnapshot snapshot() const;
  ActionLimits limits() const;
  const SafetyConfig& config() const { return config_; }

 private:
  void record(InterventionKind kind, const std::string& reason, double now_s);
  void latch(InterventionKind kind, const std::string& reason, double now_s);
  std::vector<double> clamp_action(const std::vector<double>& desired, double now_s);

  bool check_status_locked(const RobotStatus& status, double now_s);
  void to_hold_locked();

  ActionLimits limits_;
  double period_s_;
  SafetyConfig config_;
  mutable std::mutex mutex_;
  std::vector<double> hold_;
  std::vector<double> prev_, prev2_;  // last two applied actions (prev2_ before prev_)
  double last_fresh_s_ = 0.0;
  bool stale_ = false;
  bool latched_ = false;
  std::string latch_reason_;
  std::optional<InterventionKind> latch_kind_;
  bool held_ = false;
  SafetyCounters counters_, episode_counters_;
  std::deque<Intervention> recent_;
  std::vector<InterventionGroup> groups_;  // by kind, in enum order; count 0 = not seen
  std::deque<Intervention> pinned_;
  double episode_start_s_ = 0.0;
};

}  // namespace vla::runtime
