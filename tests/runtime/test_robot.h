// Real, small implementations of the runtime interfaces for the executor and safety tests:
// a RecordingRobot (a point robot whose actions are checked against its limits on arrival, so
// a limit broken anywhere upstream fails the test) and a ScriptedSource (an ActionSource
// producing seeded random chunks, with switches for NaN chunks, failures, pauses and stale
// sequence numbers).
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "vla/core/error.h"
#include "vla/runtime/action_source.h"
#include "vla/runtime/robot.h"

namespace vla::runtime::testing {

using SteadyTime = std::chrono::steady_clock::time_point;

inline ActionLimits test_limits() {
  ActionLimits l;
  l.names = {"x", "y", "z"};
  l.min = {-1.0, 0.0, -0.5};
  l.max = {1.0, 2.0, 0.5};
  l.max_velocity = {2.0, 1.0, kUnlimited};
  l.max_acceleration = {20.0, kUnlimited, 50.0};
  l.max_step = {kUnlimited, 0.015, 0.01};
  return l;
}

// Applies actions to nothing but a log, checking each against the limits relative to the
// previous applied actions (rate limits restart from the hold action after a stop()).
class RecordingRobot : public Robot {
 public:
  RecordingRobot(ActionLimits limits, double period_s)
      : limits_(std::move(limits)), period_(period_s) {
    prev_ = prev2_ = hold_action();
  }

  Observation observe() override {
    std::lock_guard lock(mutex_);
    Observation o;
    o.state = prev_;
    o.time_s = time_;
    return o;
  }
  void apply(const std::vector<double>& a) override {
    std::lock_guard lock(mutex_);
    const double t = period_, tol = 1e-9;
    if (a.size() != prev_.size()) violations_.push_back("size");
    for (std::size_t i = 0; i < a.size() && i < prev_.size(); ++i) {
      const std::string d = " in dimension " + std::to_string(i);
      if (!std::isfinite(a[i])) violations_.push_back("non-finite" + d);
      if (a[i] < limits_.min[i] - tol || a[i] > limits_.max[i] + tol) {
        violations_.push_back("value " + std::to_string(a[i]) + d);
      }
      const double step = std::abs(a[i] - prev_[i]);
      if (step > limits_.max_velocity[i] * t + tol) violations_.push_back("velocity" + d);
      if (step > limits_.max_step[i] + tol) violations_.push_back("step" + d);
      const double acc = std::abs(a[i] - 2 * prev_[i] + prev2_[i]);
      if (acc > limits_.max_acceleration[i] * t * t + tol) violations_.push_back("accel" + d);
    }
    prev2_ = prev_;
    prev_ = a;
    applied_.push_back(a);
    apply_times_.push_back(std::chrono::steady_clock::now());
    time_ += period_;
    ++steps_;
  }
  CommandOutcome execute_command(const std::string&, const CommandTick&) override {
    CommandOutcome o;
    o.reason = "the recording robot takes no JSON commands";
    return o;
  }
  void stop() override {
    std::lock_guard lock(mutex_);
    prev_ = prev2_ = hold_action();
    stop_times_.push_back(std::chrono::steady_clock::now());
    time_ += period_;
  }
  RobotStatus status() const override {
    std::lock_guard lock(mutex_);
    RobotStatus s;
    s.time_s = time_;
    s.state = prev_;
    s.velocity = {0.0};
    s.steps = steps_;
    s.collision = collision_;
    if (!ended_at_.empty()) {  // end_at(): the episode is over at that object
      s.episode_done = true;
      s.target = "medkit";
      s.reached = ended_at_;
      s.success = ended_at_ == s.target;
    }
    return s;
  }
  void reset(std::uint64_t, const std::string&) override {
    std::lock_guard lock(mutex_);
    prev_ = prev2_ = hold_action();
    time_ = 0;
  }
  nlohmann::json scene() const override { return nlohmann::json::object(); }
  ActionLimits limits() const override { return limits_; }
  std::vector<double> hold_action() const override {
    std::vector<double> h(limits_.min.size());
    for (std::size_t i = 0; i < h.size(); ++i)
      h[i] = std::clamp(0.0, limits_.min[i], limits_.max[i]);
    return h;
  }
  double control_period_s() const override { return period_; }
  bool simulated() const override { return simulated_.load(); }
  std::atomic<bool> simulated_{false};  // its clock is its own: faster than real time allowed

  // From now on the robot reports its episode over, at `object` (target "medkit").
  void end_at(const std::string& object) {
    std::lock_guard lock(mutex_);
    ended_at_ = object;
  }
  void set_collision(bool c) {
    std::lock_guard lock(mutex_);
    collision_ = c;
  }
  std::vector<std::string> violations() const {
    std::lock_guard lock(mutex_);
    return violations_;
  }
  std::vector<std::vector<double>> applied() const {
    std::lock_guard lock(mutex_);
    return applied_;
  }
  std::vector<SteadyTime> apply_times() const {
    std::lock_guard lock(mutex_);
    return apply_times_;
  }
  std::vector<SteadyTime> stop_times() const {
    std::lock_guard lock(mutex_);
    return stop_times_;
  }

 private:
  ActionLimits limits_;
  double period_;
  mutable std::mutex mutex_;
  std::vector<double> prev_, prev2_;
  double time_ = 0.0;
  int steps_ = 0;
  bool collision_ = false;
  std::string ended_at_;
  std::vector<std::string> violations_;
  std::vector<std::vector<double>> applied_;
  std::vector<SteadyTime> apply_times_, stop_times_;
};

// Seeded random chunks in [-scale, scale] per dimension (well beyond typical limits).
class ScriptedSource : public ActionSource {
 public:
  ScriptedSource(int horizon, int dim, double dt_s, double scale = 5.0)
      : horizon_(horizon), dim_(dim), dt_(dt_s), scale_(scale) {}

  ActionSourceInfo info() const override {
    ActionSourceInfo i;
    i.head = "scripted";
    i.horizon = horizon_;
    i.action_dim = dim_;
    i.dt_s = dt_;
    return i;
  }
  ActionReply infer(const ActionRequest& request) override {
    const int n = ++calls_;
    if (fail_after_ >= 0 && n > fail_after_) {
      throw Error(ErrorCategory::kInternal, "scripted inference failure");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(latency_ms_));
    std::mt19937_64 rng(request.seed);
    std::uniform_real_distribution<double> u(-scale_, scale_);
    ActionReply r;
    const std::uint64_t fixed = fixed_sequence_.load();
    r.sequence = fixed != 0 ? fixed : request.sequence;
    r.dt_s = dt_;
    r.actions.assign(horizon_, std::vector<double>(dim_));
    for (auto& row : r.actions) {
      for (double& x : row) x = u(rng);
    }
    if (nan_every_ > 0 && n % nan_every_ == 0) r.actions[horizon_ / 2][0] = std::nan("");
    if (inf_every_ > 0 && n % inf_every_ == 0) r.actions[0].back() = INFINITY;
    {
      std::lock_guard lock(mutex_);
      last_reply_ = std::chrono::steady_clock::now();
    }
    return r;
  }

  int calls() const { return calls_.load(); }
  SteadyTime last_reply() const {
    std::lock_guard lock(mutex_);
    return last_reply_;
  }
  std::atomic<int> nan_every_{0}, inf_every_{0}, fail_after_{-1}, latency_ms_{5};
  std::atomic<std::uint64_t> fixed_sequence_{0};

 private:
  int horizon_, dim_;
  double dt_, scale_;
  std::atomic<int> calls_{0};
  mutable std::mutex mutex_;
  SteadyTime last_reply_{};
};

// Polls `done` every 10 ms for up to `timeout_s` seconds.
template <class F>
bool wait_for(F done, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

}  // namespace vla::runtime::testing
