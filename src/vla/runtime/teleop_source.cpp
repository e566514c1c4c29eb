#include "vla/runtime/teleop_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "vla/core/error.h"
#include "vla/sim/world.h"

namespace vla::runtime {
namespace {

// The space the operator commands in: the world's ee deltas where its first interface holds
// joint positions and it can convert them (a person steers a hand, not six joints), else the
// first interface itself.
const sim::ActionSpace& pick_command_space(const sim::World& world,
                                           std::unique_ptr<sim::ActionConverter>& converter) {
  const sim::Features& f = world.features();
  if (f.actions.empty()) {
    throw_invalid_argument("teleop: the " + world.name() + " world declares no action interface");
  }
  const sim::ActionSpace& first = f.actions.front();
  if (first.interface == sim::ActionInterface::kJsonCommand) {
    throw_invalid_argument("teleop: the " + world.name() +
                           " world's first interface takes text commands, not continuous ones");
  }
  if (first.interface == sim::ActionInterface::kJointPosition &&
      f.takes(sim::ActionInterface::kEndEffectorDelta)) {
    converter = world.make_action_converter(sim::ActionInterface::kEndEffectorDelta);
    if (converter) return f.action(sim::ActionInterface::kEndEffectorDelta);
  }
  return first;
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

void TeleopConfig::validate() const {
  if (!(deadman_s > 0) || !std::isfinite(deadman_s)) {
    throw_bad_config("teleop.deadman_s must be a positive number of seconds");
  }
  if (horizon < 1 || horizon > 1000) throw_bad_config("teleop.horizon must be in [1, 1000]");
  if (!(dt_s > 0) || !std::isfinite(dt_s)) {
    throw_bad_config("teleop.dt_s must be a positive number of seconds");
  }
}

nlohmann::json to_json(const TeleopStatus& s) {
  return {{"interface", s.interface},
          {"names", s.names},
          {"min", s.min},
          {"max", s.max},
          {"command", s.command},
          {"command_age_s", s.command_age_s},
          {"active", s.active},
          {"deadman_s", s.deadman_s},
          {"commands", s.commands},
          {"rejected", s.rejected}};
}

TeleopSource::TeleopSource(const sim::World& world, TeleopConfig config, Clock clock)
    : world_(world), config_((config.validate(), config)), clock_(std::move(clock)) {
  if (!clock_) {
    const auto epoch = std::chrono::steady_clock::now();
    clock_ = [epoch] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch).count();
    };
  }
  space_ = &pick_command_space(world_, converter_);
  action_dim_ = world_.features().actions.front().dim();
}

TeleopSource::~TeleopSource() = default;

const sim::ActionSpace& TeleopSource::command_space() const {
  return *space_;
}

void TeleopSource::command(const std::vector<double>& values) {
  const sim::ActionSpace& s = *space_;
  std::string bad;
  if (values.size() != static_cast<std::size_t>(s.dim())) {
    bad = "a " + sim::to_string(s.interface) + " command has " + std::to_string(s.dim()) +
          " values, got " + std::to_string(values.size());
  }
  for (std::size_t i = 0; bad.empty() && i < values.size(); ++i) {
    const std::string name = "value " + std::to_string(i) + " (" + s.names[i] + ")";
    if (!std::isfinite(values[i])) {
      bad = name + " is not a finite number";
    } else if (values[i] < s.min[i] || values[i] > s.max[i]) {
      bad = name + " = " + number(values[i]) + " is outside [" + number(s.min[i]) + ", " +
            number(s.max[i]) + "]";
    }
  }
  std::lock_guard lock(mutex_);
  if (!bad.empty()) {
    ++rejected_;
    throw_invalid_argument("teleop: " + bad);
  }
  command_ = values;
  command_s_ = clock_();
  ++commands_;
}

void TeleopSource::release() {
  std::lock_guard lock(mutex_);
  command_s_ = -1e300;
}

std::vector<double> TeleopSource::still_command_locked() const {
  // Rates go to zero; a value named "gripper" is a position and keeps the last command (open,
  // its upper bound, before any), so releasing the keys never drops what the arm holds.
  std::vector<double> still(static_cast<std::size_t>(space_->dim()), 0.0);
  for (std::size_t i = 0; i < still.size(); ++i) {
    if (space_->names[i] != "gripper") continue;
    still[i] = command_.size() == still.size() ? command_[i] : space_->max[i];
  }
  return still;
}

std::vector<double> TeleopSource::chain_base_locked(const std::vector<double>& measured,
                                                    double now) const {
  if (chain_rows_.empty()) return measured;
  // Row k of the last chunk is the target for chain_start_s_ + k * dt; the new chunk's first
  // row is one period after its base, so the base is the target one period before now.
  const long k = std::lround((now - chain_start_s_) / config_.dt_s) - 1;
  if (k < -1 || k >= static_cast<long>(chain_rows_.size())) return measured;  // a gap
  const std::vector<double>& target = k < 0 ? chain_base_ : chain_rows_[static_cast<size_t>(k)];
  std::vector<double> base = measured;
  const std::size_t joints = std::min(base.size(), target.size() - 1);  // the last is the gripper
  for (std::size_t i = 0; i < joints; ++i) {
    if (std::abs(target[i] - measured[i]) > kMaxTargetLeadRad) return measured;  // blocked arm
    base[i] = target[i];
  }
  return base;
}

TeleopStatus TeleopSource::status() const {
  TeleopStatus s;
  s.interface = sim::to_string(space_->interface);
  s.names = space_->names;
  s.min = space_->min;
  s.max = space_->max;
  s.deadman_s = config_.deadman_s;
  std::lock_guard lock(mutex_);
  s.command = command_;
  if (commands_ > 0) s.command_age_s = clock_() - command_s_;
  if (s.command_age_s > 1e9) s.command_age_s = -1.0;  // released
  s.active = s.command_age_s >= 0 && s.command_age_s < config_.deadman_s;
  s.commands = commands_;
  s.rejected = rejected_;
  return s;
}

ActionSourceInfo TeleopSource::info() const {
  ActionSourceInfo info;
  info.head = "teleop";
  info.horizon = config_.horizon;
  info.action_dim = action_dim_;
  info.dt_s = config_.dt_s;
  const sim::Features& f = world_.features();
  for (const sim::CameraFeature& c : f.cameras) {
    if (c.optional) continue;
    info.cameras.push_back(c.name);  // the session shows (and records) the first
    break;
  }
  info.state_dim = static_cast<int>(f.state.size());
  return info;
}

ActionReply TeleopSource::infer(const ActionRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  ActionReply reply;
  reply.sequence = request.sequence;
  reply.dt_s = config_.dt_s;
  std::lock_guard lock(mutex_);
  const double now = clock_();
  const double until = command_s_ + config_.deadman_s;
  const std::vector<double> still = still_command_locked();
  const bool have = command_.size() == still.size();
  reply.actions.reserve(static_cast<std::size_t>(config_.horizon));
  for (int k = 0; k < config_.horizon; ++k) {
    const bool fresh = have && now + k * config_.dt_s < until;
    reply.actions.push_back(fresh ? command_ : still);
  }
  if (converter_) {
    const std::vector<double> base = chain_base_locked(request.observation.state, now);
    reply.actions = converter_->convert(reply.actions, base);
    chain_rows_ = reply.actions;
    chain_base_ = base;
    chain_start_s_ = now;
  } else if (space_->interface == sim::ActionInterface::kJointPosition) {
    // Position commands without a converter: the still rows hold the observed joints.
    for (std::vector<double>& row : reply.actions) {
      if (row != still) continue;
      for (std::size_t i = 0; i < row.size() && i < request.observation.state.size(); ++i) {
        if (space_->names[i] != "gripper") row[i] = request.observation.state[i];
      }
    }
  }
  reply.latency_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return reply;
}

}  // namespace vla::runtime
