#include "vla/runtime/safety.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "vla/core/error.h"
#include "vla/core/json_command.h"
#include "vla/core/log.h"

namespace vla::runtime {
namespace {

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// Largest per-tick change u >= 0 from which braking at `alpha` per tick² still stops before a
// bound `room` away: u + u²/(2α) <= room.
double braking_step(double room, double alpha) {
  if (!std::isfinite(room) || !std::isfinite(alpha)) return std::max(0.0, room);
  if (room <= 0) return 0.0;
  return alpha * (std::sqrt(1.0 + 2.0 * room / alpha) - 1.0);
}

// Largest step u >= 0 toward a requested value `room` away after which the following ticks,
// each changing the step by at most `alpha`, stop exactly there: u + Σ_k max(0, u − kα) <= room.
// Discrete, not braking_step's continuous bound: from rest, a request within α is one step.
double stopping_step(double room, double alpha) {
  if (!std::isfinite(room) || !std::isfinite(alpha) || alpha <= 0) return std::max(0.0, room);
  if (room <= 0) return 0.0;
  // For u in [nα, (n+1)α] the sum has n positive terms: (n+1)u − αn(n+1)/2 <= room.
  const int guess = static_cast<int>(std::sqrt(2.0 * room / alpha));
  for (int n = std::max(0, guess - 2);; ++n) {
    const double u = room / (n + 1) + alpha * n / 2.0;
    if (u <= (n + 1) * alpha) return u;
  }
}

constexpr int kKinds = static_cast<int>(InterventionKind::kCommandRefused) + 1;
constexpr std::size_t kMaxPinned = 32;  // latching events kept per episode
const char* const kHeldReason = "e-stop reset: stopped until the operator starts";

std::int64_t& counter_of(SafetyCounters& c, InterventionKind kind) {
  switch (kind) {
    case InterventionKind::kNonFinite:
      return c.non_finite;
    case InterventionKind::kPositionClamp:
      return c.position_clamp;
    case InterventionKind::kVelocityClamp:
      return c.velocity_clamp;
    case InterventionKind::kAccelerationClamp:
      return c.acceleration_clamp;
    case InterventionKind::kStepClamp:
      return c.step_clamp;
    case InterventionKind::kWorkspace:
      return c.workspace;
    case InterventionKind::kStale:
      return c.stale;
    case InterventionKind::kEstop:
      return c.estop;
    case InterventionKind::kCollision:
      return c.collision;
    case InterventionKind::kFall:
      return c.fall;
    case InterventionKind::kCommandClamp:
      return c.command_clamp;
    case InterventionKind::kCommandRefused:
      return c.command_refused;
  }
  throw Error(ErrorCategory::kInternal, "safety layer: unknown intervention kind");
}

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

}  // namespace

std::string to_string(InterventionKind kind) {
  switch (kind) {
    case InterventionKind::kNonFinite:
      return "non_finite";
    case InterventionKind::kPositionClamp:
      return "position_clamp";
    case InterventionKind::kVelocityClamp:
      return "velocity_clamp";
    case InterventionKind::kAccelerationClamp:
      return "acceleration_clamp";
    case InterventionKind::kStepClamp:
      return "step_clamp";
    case InterventionKind::kWorkspace:
      return "workspace";
    case InterventionKind::kStale:
      return "stale";
    case InterventionKind::kEstop:
      return "estop";
    case InterventionKind::kCollision:
      return "collision";
    case InterventionKind::kFall:
      return "fall";
    case InterventionKind::kCommandClamp:
      return "command_clamp";
    case InterventionKind::kCommandRefused:
      return "command_refused";
  }
  return "?";
}

bool is_latching(InterventionKind kind) {
  return kind == InterventionKind::kEstop || kind == InterventionKind::kCollision ||
         kind == InterventionKind::kFall || kind == InterventionKind::kWorkspace;
}

std::string safety_state(const SafetySnapshot& s, double now_s) {
  if (s.latched) return "latched";
  if (s.held) return "held";
  if (s.stale) return "stale";
  for (const InterventionGroup& g : s.groups) {
    if (!is_latching(g.kind) && g.kind != InterventionKind::kStale &&
        now_s - g.last_s <= kInterveningWindowS) {
      return "intervening";
    }
  }
  return "ok";
}

std::int64_t SafetyCounters::total() const {
  return non_finite + position_clamp + velocity_clamp + acceleration_clamp + step_clamp +
         workspace + stale + estop + collision + fall + command_clamp + command_refused;
}

void SafetyConfig::validate() const {
  if (!(stale_timeout_s > 0) || !std::isfinite(stale_timeout_s)) {
    throw_bad_config("safety.stale_timeout_s must be a positive number of seconds");
  }
  if (recent_capacity < 1 || recent_capacity > 100000) {
    throw_bad_config("safety.recent_capacity must be in [1, 100000]");
  }
}

SafetyLayer::SafetyLayer(ActionLimits limits, double control_period_s, SafetyConfig config)
    : limits_(std::move(limits)), period_s_(control_period_s), config_(config) {
  limits_.validate();
  config_.validate();
  if (!(period_s_ > 0) || !std::isfinite(period_s_)) {
    throw_invalid_argument("safety layer: control period must be > 0 seconds");
  }
  if (limits_.names.empty()) {
    for (int i = 0; i < limits_.dim(); ++i) limits_.names.push_back("a" + std::to_string(i));
  }
  hold_.assign(limits_.min.size(), 0.0);
  for (std::size_t i = 0; i < hold_.size(); ++i) {
    hold_[i] = std::clamp(0.0, limits_.min[i], limits_.max[i]);
  }
  prev_ = prev2_ = hold_;
  groups_.resize(kKinds);
  for (int k = 0; k < kKinds; ++k) groups_[k].kind = static_cast<InterventionKind>(k);
}

void SafetyLayer::restart(const std::vector<double>& hold, double now_s) {
  std::lock_guard lock(mutex_);
  if (static_cast<int>(hold.size()) != limits_.dim() || !all_finite(hold)) {
    throw_invalid_argument("safety layer: hold action must have " + std::to_string(limits_.dim()) +
                           " finite values");
  }
  hold_ = hold;
  prev_ = prev2_ = hold_;
  last_fresh_s_ = now_s;
  stale_ = false;
}

void SafetyLayer::record(InterventionKind kind, const std::string& reason, double now_s) {
  ++counter_of(counters_, kind);
  ++counter_of(episode_counters_, kind);
  InterventionGroup& g = groups_[static_cast<int>(kind)];
  if (g.count++ == 0) g.first_s = now_s;
  g.last_s = now_s;
  g.last_reason = reason;
  if (is_latching(kind)) {
    pinned_.push_back(Intervention{now_s, now_s, kind, reason, 1});
    while (pinned_.size() > kMaxPinned) pinned_.pop_front();
  }
  const bool clamp =
      kind == InterventionKind::kPositionClamp || kind == InterventionKind::kVelocityClamp ||
      kind == InterventionKind::kAccelerationClamp || kind == InterventionKind::kStepClamp;
  if (clamp) {
    log::debug("safety: {} ({})", reason, to_string(kind));
  } else {
    log::warn("safety: {} ({})", reason, to_string(kind));
  }
  // Clamps repeat every tick while a policy pushes a limit: one entry with a count says it.
  if (!recent_.empty() && recent_.back().kind == kind && recent_.back().reason == reason) {
    ++recent_.back().count;
    recent_.back().last_s = now_s;
    return;
  }
  recent_.push_back(Intervention{now_s, now_s, kind, reason, 1});
  while (recent_.size() > static_cast<std::size_t>(config_.recent_capacity)) recent_.pop_front();
}

void SafetyLayer::latch(InterventionKind kind, const std::string& reason, double now_s) {
  record(kind, reason, now_s);
  if (latched_) return;  // the first cause stays the reported one
  latched_ = true;
  held_ = false;
  latch_kind_ = kind;
  latch_reason_ = to_string(kind) + ": " + reason;
  to_hold_locked();
}

void SafetyLayer::to_hold_locked() {
  prev_ = prev2_ = hold_;
}

bool SafetyLayer::admit_chunk(const std::vector<std::vector<double>>& actions, double now_s) {
  std::lock_guard lock(mutex_);
  if (actions.empty()) {
    record(InterventionKind::kNonFinite, "empty action chunk rejected", now_s);
    return false;
  }
  for (std::size_t r = 0; r < actions.size(); ++r) {
    if (static_cast<int>(actions[r].size()) != limits_.dim()) {
      record(InterventionKind::kNonFinite,
             "chunk rejected: a row has " + std::to_string(actions[r].size()) +
                 " values, the robot takes " + std::to_string(limits_.dim()),
             now_s);
      return false;
    }
    if (!all_finite(actions[r])) {
      record(InterventionKind::kNonFinite, "chunk with NaN/Inf values rejected", now_s);
      return false;
    }
  }
  last_fresh_s_ = now_s;
  return true;
}

void SafetyLayer::mark_fresh(double now_s) {
  std::lock_guard lock(mutex_);
  last_fresh_s_ = now_s;
}

bool SafetyLayer::check_status_locked(const RobotStatus& status, double now_s) {
  if (latched_) return true;
  if (status.collision) {
    latch(InterventionKind::kCollision, "the robot reported a collision", now_s);
  } else if (status.fallen) {
    latch(InterventionKind::kFall, "the robot reported a fall", now_s);
  } else if (!limits_.workspace_min.empty() &&
             status.position.size() == limits_.workspace_min.size()) {
    for (std::size_t i = 0; i < status.position.size(); ++i) {
      const double x = status.position[i];
      if (!(x >= limits_.workspace_min[i] && x <= limits_.workspace_max[i])) {
        latch(InterventionKind::kWorkspace,
              "position[" + std::to_string(i) + "] = " + fmt(x) + " outside the workspace [" +
                  fmt(limits_.workspace_min[i]) + ", " + fmt(limits_.workspace_max[i]) + "]",
              now_s);
        break;
      }
    }
  }
  return latched_;
}

bool SafetyLayer::check_status(const RobotStatus& status, double now_s) {
  std::lock_guard lock(mutex_);
  return check_status_locked(status, now_s);
}

std::vector<double> SafetyLayer::clamp_action(const std::vector<double>& desired, double now_s) {
  const double t = period_s_;
  std::vector<double> out(desired.size());
  bool hit[4] = {false, false, false, false};  // position, velocity, acceleration, step
  std::string which[4];
  for (std::size_t i = 0; i < desired.size(); ++i) {
    const double lo = limits_.min[i], hi = limits_.max[i];
    const double p = prev_[i], u_prev = prev_[i] - prev2_[i];
    const double v_step = limits_.max_velocity[i] * t;
    const double step = std::min(v_step, limits_.max_step[i]);
    const double alpha = limits_.max_acceleration[i] * t * t;
    // Each limit is an interval for the new value; [lower, upper] is their intersection.
    struct Bound {
      double value;
      int kind;
    };
    const Bound lowers[] = {{lo, 0},
                            {p - step, v_step <= limits_.max_step[i] ? 1 : 3},
                            {p + u_prev - alpha, 2},
                            {p - braking_step(p - lo, alpha), 0}};
    const Bound uppers[] = {{hi, 0},
                            {p + step, v_step <= limits_.max_step[i] ? 1 : 3},
                            {p + u_prev + alpha, 2},
                            {p + braking_step(hi - p, alpha), 0}};
    Bound lower = lowers[0], upper = uppers[0];
    for (const Bound& b : lowers) {
      if (b.value > lower.value) lower = b;
    }
    for (const Bound& b : uppers) {
      if (b.value < upper.value) upper = b;
    }
    if (lower.value > upper.value) {
      // Only reachable from an inconsistent start (a hold action outside the bounds): keep the
      // value and step limits, give up smoothness.
      lower = {std::max(lo, p - step), 0};
      upper = {std::min(hi, p + step), 0};
      if (lower.value > upper.value) lower.value = upper.value = std::clamp(p, lo, hi);
    }
    // Brake in time to stop at the requested value instead of carrying past it: a step in the
    // request (a teleop key, a new chunk far from the last) reached at speed would otherwise
    // overshoot by about u²/2α. Never past the hard bounds: when already too fast to stop, the
    // acceleration limit's own overshoot is the least there is.
    const double to_go = desired[i] - p;
    if (to_go > 0) {
      const double b = std::max(lower.value, p + stopping_step(to_go, alpha));
      if (b < upper.value) upper = {b, 2};
    } else if (to_go < 0) {
      const double b = std::min(upper.value, p - stopping_step(-to_go, alpha));
      if (b > lower.value) lower = {b, 2};
    }
    double a = desired[i];
    const Bound* binding = nullptr;
    if (a < lower.value) {
      a = lower.value;
      binding = &lower;
    } else if (a > upper.value) {
      a = upper.value;
      binding = &upper;
    }
    if (binding != nullptr && std::abs(a - desired[i]) > 1e-12) {
      hit[binding->kind] = true;
      if (!which[binding->kind].empty()) which[binding->kind] += ",";
      which[binding->kind] += limits_.names[i];
    }
    out[i] = a;
  }
  const InterventionKind kinds[4] = {
      InterventionKind::kPositionClamp, InterventionKind::kVelocityClamp,
      InterventionKind::kAccelerationClamp, InterventionKind::kStepClamp};
  const char* words[4] = {"value bound", "velocity limit", "acceleration limit", "step limit"};
  for (int k = 0; k < 4; ++k) {
    if (hit[k]) record(kinds[k], which[k] + " clamped to the " + words[k], now_s);
  }
  return out;
}

SafetyDecision SafetyLayer::filter(const std::optional<std::vector<double>>& desired,
                                   const RobotStatus& status, double now_s) {
  std::lock_guard lock(mutex_);
  SafetyDecision d;
  auto stop = [&](std::string reason) {
    to_hold_locked();
    d.stop = true;
    d.reason = std::move(reason);
    return d;
  };
  if (check_status_locked(status, now_s)) return stop(latch_reason_);
  if (held_) return stop(kHeldReason);  // not stale: the operator stopped it
  const double age = now_s - last_fresh_s_;
  if (age > config_.stale_timeout_s) {
    const std::string reason =
        "no fresh command for " + fmt(age) + " s (timeout " + fmt(config_.stale_timeout_s) + " s)";
    if (!stale_) record(InterventionKind::kStale, "no fresh command within the timeout", now_s);
    stale_ = true;
    return stop(reason);
  }
  if (!desired) return stop("waiting for actions");
  if (static_cast<int>(desired->size()) != limits_.dim() || !all_finite(*desired)) {
    record(InterventionKind::kNonFinite, "non-finite or mis-sized action not applied", now_s);
    return stop("non-finite action");
  }
  stale_ = false;
  d.action = clamp_action(*desired, now_s);
  prev2_ = prev_;
  prev_ = d.action;
  return d;
}

CommandCheck SafetyLayer::check_command(const std::string& json, double now_s) {
  std::lock_guard lock(mutex_);
  CommandCheck c;
  if (latched_) {
    c.reason = "refused: " + latch_reason_;
    record(InterventionKind::kCommandRefused, "command refused while stopped", now_s);
    return c;
  }
  if (held_) {
    c.reason = std::string("refused: ") + kHeldReason;  // the operator's stop, not the policy's
    return c;
  }
  std::optional<JsonCommand> cmd = parse_json_command(json).command;
  if (!cmd) {
    c.reason = "refused: not a valid seed-001 command";
    record(InterventionKind::kCommandRefused, "invalid command refused", now_s);
    return c;
  }
  if (cmd->kind == JsonCommand::Kind::kMove && cmd->distance_m > limits_.max_command_distance_m) {
    c.reason = "move " + fmt(cmd->distance_m) + " m clamped to " +
               fmt(limits_.max_command_distance_m) + " m";
    cmd->distance_m = limits_.max_command_distance_m;
    record(InterventionKind::kCommandClamp, "move distance clamped", now_s);
  }
  if (cmd->kind == JsonCommand::Kind::kRotate && cmd->angle_deg > limits_.max_command_angle_deg) {
    c.reason = "rotate " + fmt(cmd->angle_deg) + " deg clamped to " +
               fmt(limits_.max_command_angle_deg) + " deg";
    cmd->angle_deg = limits_.max_command_angle_deg;
    record(InterventionKind::kCommandClamp, "rotation angle clamped", now_s);
  }
  c.allowed = true;
  c.command = cmd->to_json_text();
  last_fresh_s_ = now_s;
  return c;
}

void SafetyLayer::estop(const std::string& reason, double now_s) {
  std::lock_guard lock(mutex_);
  latch(InterventionKind::kEstop, reason.empty() ? std::string("e-stop") : reason, now_s);
}

void SafetyLayer::reset_estop(double now_s) {
  std::lock_guard lock(mutex_);
  if (!latched_) return;
  log::info("safety: reset ({} cleared); held until started", latch_reason_);
  latched_ = false;
  latch_reason_.clear();
  latch_kind_.reset();
  held_ = true;
  stale_ = false;
  last_fresh_s_ = now_s;
  to_hold_locked();
}

bool SafetyLayer::resume(double now_s) {
  std::lock_guard lock(mutex_);
  if (latched_) return false;
  if (!held_) return true;  // running already: its rate limits must not restart
  log::info("safety: started after a reset");
  held_ = false;
  stale_ = false;
  last_fresh_s_ = now_s;  // the first chunk after a start is still on its way
  to_hold_locked();
  return true;
}

bool SafetyLayer::held() const {
  std::lock_guard lock(mutex_);
  return held_;
}

bool SafetyLayer::stopped() const {
  std::lock_guard lock(mutex_);
  return latched_ || held_;
}

void SafetyLayer::begin_episode(double now_s) {
  std::lock_guard lock(mutex_);
  episode_counters_ = SafetyCounters{};
  for (InterventionGroup& g : groups_) g = InterventionGroup{g.kind};
  pinned_.clear();
  episode_start_s_ = now_s;
}

void SafetyLayer::set_limits(ActionLimits limits) {
  limits.validate();
  if (limits.names.empty()) {
    for (int i = 0; i < limits.dim(); ++i) limits.names.push_back("a" + std::to_string(i));
  }
  std::lock_guard lock(mutex_);
  if (limits.dim() != limits_.dim()) {
    throw_invalid_argument("safety layer: new limits have " + std::to_string(limits.dim()) +
                           " dimensions, the robot had " + std::to_string(limits_.dim()));
  }
  limits_ = std::move(limits);
  for (std::size_t i = 0; i < hold_.size(); ++i) {
    hold_[i] = std::clamp(hold_[i], limits_.min[i], limits_.max[i]);
  }
  to_hold_locked();
}

ActionLimits SafetyLayer::limits() const {
  std::lock_guard lock(mutex_);
  return limits_;
}

bool SafetyLayer::latched() const {
  std::lock_guard lock(mutex_);
  return latched_;
}

SafetySnapshot SafetyLayer::snapshot() const {
  std::lock_guard lock(mutex_);
  SafetySnapshot s;
  s.counters = counters_;
  s.recent.assign(recent_.begin(), recent_.end());
  s.episode_counters = episode_counters_;
  for (const InterventionGroup& g : groups_) {
    if (g.count > 0) s.groups.push_back(g);
  }
  std::stable_sort(s.groups.begin(), s.groups.end(),
                   [](const auto& a, const auto& b) { return a.last_s > b.last_s; });
  s.pinned.assign(pinned_.begin(), pinned_.end());
  s.episode_start_s = episode_start_s_;
  s.latched = latched_;
  s.latch_reason = latch_reason_;
  s.latch_kind = latch_kind_;
  s.held = held_;
  s.stale = stale_;
  return s;
}

}  // namespace vla::runtime
