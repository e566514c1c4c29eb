#include "vla/sim/worlds/loco/loco_gait_task.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <thread>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/env_settings.h"
#include "vla/sim/model.h"
#include "vla/sim/worlds/loco/loco_gait_io.h"
#include "vla/sim/worlds/loco/loco_model.h"

namespace vla::sim::loco {
namespace {

constexpr double kControlHz = kControllerHz;
constexpr int kSubsteps = 5;  // 250 Hz physics (LocoModelOptions::timestep_s)

// Per-step terms averaged over the environments for logs (RlStepResult::terms).
enum Term {
  kReward,
  kLin,
  kYaw,
  kHeight,
  kOrient,
  kVz,
  kAngXY,
  kRate,
  kTorque,
  kStand,
  kDrift,
  kErrForward,
  kErrLateral,
  kErrYawRate,
  kErrHeight,
  kFalls,
  kTermCount
};
const char* const kTermNames[kTermCount] = {
    "reward",      "r_lin",         "r_yaw",      "r_height", "p_orient", "p_vz",
    "p_ang_xy",    "p_action_rate", "p_torque",   "p_stand",  "p_drift",  "err_forward",
    "err_lateral", "err_yaw_rate",  "err_height", "falls"};

struct Weights {
  double episode_s = 10.0;
  double fall_penalty = 2.0;
  double drift_weight = 1.0;
  double stand_weight = 1.0;
  int protocol = 0;  // 1: the test protocol (GaitSchedule) and its metrics
  int disturb = 1;   // protocol: replayed arm motions on (1) or arms at rest (0)
};

// What the test protocol measures, per environment, summed over its episodes.
struct ProtocolMetrics {
  double stop_error_m = 0.0;  // distance moved while told to stand after moving
  int stops = 0;
  double yaw_drift_deg = 0.0;  // heading change over a segment whose yaw flag is 0
  int straight_segments = 0;
  // Distance covered along the commanded direction over what cruise speed would cover, in
  // forward and lateral segments: a controller that stops well but never walks scores 0 here.
  double walk_ratio = 0.0;
  int walks = 0;
  int falls = 0;
  long long steps = 0;
};

struct GaitEnv {
  std::unique_ptr<Data> data;
  std::unique_ptr<GaitSchedule> schedule;
  Rng rng;
  std::uint64_t episode = 0;
  GaitAction previous{};
  int steps = 0;
  double clock_s = 0.0;
  double yaw_ref = 0.0;
  int phase = 1;  // of the running episode
  std::array<double, kTermCount> terms{};
  float reward = 0.0f;
  bool terminated = false, truncated = false;
  GaitObservation observation{}, final_observation{};
  double segment_x = 0.0, segment_y = 0.0, segment_yaw = 0.0;  // where the segment started
  int segment_steps = 0;
  bool previous_moving = false;  // the segment before it moved
  ProtocolMetrics metrics;
};

class GaitTask : public RlTask {
 public:
  GaitTask(GaitKind kind, const RlOptions& options) : kind_(kind), threads_(options.threads) {
    apply_env_settings(kind == GaitKind::kLmo ? "loco lmo task" : "loco velocity task",
                       options.settings,
                       {{"episode_s", &weights_.episode_s},
                        {"fall_penalty", &weights_.fall_penalty},
                        {"drift_weight", &weights_.drift_weight},
                        {"stand_weight", &weights_.stand_weight},
                        {"protocol", nullptr, &weights_.protocol},
                        {"disturb", nullptr, &weights_.disturb}});
    if (options.num_envs < 1) throw_invalid_argument("an RL task needs at least one environment");
    if (options.threads < 1) throw_invalid_argument("an RL task needs at least one thread");
    if (!(weights_.episode_s > 0.0)) throw_invalid_argument("episode_s must be positive");
    model_ = Model::from_xml(gait_model_xml(LocoModelOptions{}), "loco gait model");
    body_ = std::make_unique<LocoBody>(model_->get());
    spec_.observation_dim = kGaitObservationDim;
    spec_.action_dim = kGaitActionDim;
    spec_.observation_names = gait_observation_names();
    spec_.action_names = gait_action_names();
    spec_.control_hz = kControlHz;
    const double episode_s = weights_.protocol ? kProtocolSeconds : weights_.episode_s;
    spec_.max_episode_steps = static_cast<int>(std::lround(episode_s * kControlHz));
    spec_.phases = 2;
    envs_.resize(options.num_envs);
    for (auto& e : envs_) e.data = std::make_unique<Data>(model_);
  }

  const RlSpec& spec() const override { return spec_; }
  int num_envs() const override { return static_cast<int>(envs_.size()); }

  std::vector<float> reset(std::uint64_t seed) override {
    seed_ = seed;
    std::vector<float> obs(envs_.size() * kGaitObservationDim);
    for (std::size_t i = 0; i < envs_.size(); ++i) {
      envs_[i].rng = Rng(mix_seed(seed, 1000 + i));
      envs_[i].episode = 0;
      envs_[i].metrics = ProtocolMetrics{};
      start_episode(envs_[i]);
      std::copy(envs_[i].observation.begin(), envs_[i].observation.end(),
                obs.begin() + static_cast<std::ptrdiff_t>(i * kGaitObservationDim));
    }
    return obs;
  }

  void step(const std::vector<float>& actions, RlStepResult& out) override {
    const std::size_t n = envs_.size();
    if (actions.size() != n * kGaitActionDim) {
      throw_invalid_argument("loco gait task: " + std::to_string(actions.size()) +
                             " action values for " + std::to_string(n) + " environments × " +
                             std::to_string(kGaitActionDim));
    }
    for (float a : actions) {
      if (!std::isfinite(a)) throw_invalid_argument("loco gait task: non-finite action value");
    }
    run_parallel([&](std::size_t i) { step_env(envs_[i], &actions[i * kGaitActionDim]); });
    collect(out);
  }

  void set_phase(int phase) override {
    if (phase < 1 || phase > spec_.phases) {
      throw_invalid_argument("loco gait task: phase " + std::to_string(phase) + " is outside 1.." +
                             std::to_string(spec_.phases));
    }
    phase_ = phase;
  }

 private:
  template <typename F>
  void run_parallel(F&& f) {
    const std::size_t n = envs_.size();
    const std::size_t t = std::min<std::size_t>(threads_, n);
    if (t <= 1) {
      for (std::size_t i = 0; i < n; ++i) f(i);
      return;
    }
    std::vector<std::thread> pool;
    for (std::size_t k = 0; k < t; ++k) {
      pool.emplace_back([&, k] {
        for (std::size_t i = k; i < n; i += t) f(i);
      });
    }
    for (auto& th : pool) th.join();
  }

  void start_episode(GaitEnv& e) {
    const std::uint64_t seed = mix_seed(e.rng.next_u64(), e.episode++);
    Rng rng(seed);
    mjData* d = e.data->get();
    mj_resetData(model_->get(), d);
    body_->place_standing(d, 0.0, 0.0, rng.uniform(-std::numbers::pi, std::numbers::pi));
    mj_forward(model_->get(), d);
    e.phase = phase_;
    ScheduleOptions so;
    so.discrete = kind_ == GaitKind::kLmo;
    so.phase = phase_;
    so.control_hz = kControlHz;
    so.protocol = weights_.protocol != 0;
    so.disturb = weights_.disturb != 0;
    e.schedule = std::make_unique<GaitSchedule>(so, mix_seed(seed, 7));
    e.previous.fill(0.0f);
    e.steps = 0;
    e.clock_s = rng.uniform(0.0, 1.0 / kGaitHz);
    const BaseState b = body_->base(d);
    e.yaw_ref = b.yaw;
    e.segment_x = b.x;
    e.segment_y = b.y;
    e.segment_yaw = b.yaw;
    e.previous_moving = false;
    e.segment_steps = 0;
    e.observation = observe(e);
  }

  std::array<float, 4> command(const GaitEnv& e) const {
    return kind_ == GaitKind::kLmo ? command_input(e.schedule->flags())
                                   : command_input(e.schedule->velocity());
  }

  GaitObservation observe(const GaitEnv& e) const {
    GaitInputs in = read_gait_inputs(*body_, e.data->get());
    in.previous = e.previous;
    in.command = command(e);
    in.clock_s = e.clock_s;
    in.stance_m = e.schedule->velocity().stance_m;
    return gait_observation(in);
  }

  void step_env(GaitEnv& e, const float* raw) {
    const mjModel* m = model_->get();
    mjData* d = e.data->get();
    GaitAction a{};
    for (int k = 0; k < kGaitActionDim; ++k) a[k] = std::clamp(raw[k], -1.0f, 1.0f);
    const VelocityCommand cmd = e.schedule->velocity();
    const LocoCommand flags = e.schedule->flags();
    body_->set_leg_targets(d, leg_targets(a, cmd.stance_m));
    body_->set_upper_targets(d, e.schedule->upper_target());
    for (int s = 0; s < kSubsteps; ++s) mj_step(m, d);
    ++e.steps;
    e.clock_s += 1.0 / kControlHz;
    reward(e, a, cmd, flags);
    e.previous = a;
    const bool segment_ended = e.schedule->advance();
    precision_terms(e, flags, segment_ended);
    ++e.segment_steps;
    if (segment_ended) measure_segment(e, flags);
    e.terminated = body_->fallen(m, d);
    ++e.metrics.steps;
    e.metrics.falls += e.terminated ? 1 : 0;
    e.truncated = !e.terminated && e.steps >= spec_.max_episode_steps;
    if (e.terminated) e.reward -= static_cast<float>(weights_.fall_penalty);
    e.terms[kFalls] = e.terminated ? 1.0 : 0.0;
    e.terms[kReward] = e.reward;
    if (e.terminated || e.truncated) {
      e.final_observation = observe(e);
      start_episode(e);
    } else {
      e.observation = observe(e);
    }
  }

  // Tracking and regularisation, common to both tasks.
  void reward(GaitEnv& e, const GaitAction& a, const VelocityCommand& cmd,
              const LocoCommand& flags) {
    const mjData* d = e.data->get();
    const BaseState b = body_->base(d);
    auto& t = e.terms;
    const double ef = b.heading_vel[0] - cmd.forward, el = b.heading_vel[1] - cmd.lateral;
    const double ey = b.angular_vel[2] - cmd.yaw_rate, eh = b.z - cmd.stance_m;
    t[kErrForward] = std::abs(ef);
    t[kErrLateral] = std::abs(el);
    t[kErrYawRate] = std::abs(ey);
    t[kErrHeight] = std::abs(eh);
    t[kLin] = std::exp(-(ef * ef + el * el) / 0.05);
    t[kYaw] = 0.5 * std::exp(-ey * ey / 0.1);
    t[kHeight] = 0.5 * std::exp(-eh * eh / 0.002);
    t[kOrient] = -2.0 * (b.gravity[0] * b.gravity[0] + b.gravity[1] * b.gravity[1]);
    t[kVz] = -1.0 * b.heading_vel[2] * b.heading_vel[2];
    t[kAngXY] = -0.05 * (b.angular_vel[0] * b.angular_vel[0] + b.angular_vel[1] * b.angular_vel[1]);
    double rate = 0.0, torque = 0.0, motion = 0.0;
    const auto tau = body_->leg_torque(d);
    const auto qd = body_->leg_qd(d);
    for (int k = 0; k < kLegJoints; ++k) {
      rate += (a[k] - e.previous[k]) * (a[k] - e.previous[k]);
      torque += tau[k] * tau[k];
      motion += qd[k] * qd[k];
    }
    t[kRate] = -0.02 * rate;
    t[kTorque] = -2e-5 * torque;
    // LMO phase 2: no leg motion when told to stand.
    const bool stand_penalty = kind_ == GaitKind::kLmo && e.phase >= 2 && !flags.moving();
    t[kStand] = stand_penalty ? -0.01 * weights_.stand_weight * motion : 0.0;
    t[kDrift] = 0.0;
    double r = 0.0;
    for (int k = kLin; k <= kStand; ++k) r += t[k];
    e.reward = static_cast<float>(r);
  }

  // LMO phase 2: hold the heading while the yaw flag is 0, with an extra penalty on the drift
  // left when such a segment ends (the heading the next task step starts from).
  void precision_terms(GaitEnv& e, const LocoCommand& flags, bool segment_ended) {
    const double yaw = body_->base(e.data->get()).yaw;
    if (kind_ != GaitKind::kLmo || flags.yaw != 0) {
      e.yaw_ref = yaw;
      return;
    }
    if (e.phase >= 2) {
      const double drift = wrap_angle(yaw - e.yaw_ref);
      double p = -2.0 * weights_.drift_weight * drift * drift;
      if (segment_ended) p -= 10.0 * weights_.drift_weight * drift * drift;
      e.terms[kDrift] = p;
      e.reward += static_cast<float>(p);
    }
    if (segment_ended) e.yaw_ref = yaw;
  }

  // The protocol's measures of the segment that just ended, then the next one's start.
  void measure_segment(GaitEnv& e, const LocoCommand& ended) {
    const BaseState b = body_->base(e.data->get());
    if (!ended.moving() && e.previous_moving) {
      e.metrics.stop_error_m += std::hypot(b.x - e.segment_x, b.y - e.segment_y);
      ++e.metrics.stops;
    }
    if (ended.yaw == 0) {
      e.metrics.yaw_drift_deg +=
          std::abs(wrap_angle(b.yaw - e.segment_yaw)) * 180.0 / std::numbers::pi;
      ++e.metrics.straight_segments;
    }
    if (ended.yaw == 0 && (ended.forward != 0) != (ended.lateral != 0)) {
      // Along the segment's start heading: forward or to the left, signed by the flag.
      const double dx = b.x - e.segment_x, dy = b.y - e.segment_y;
      const double c = std::cos(e.segment_yaw), s = std::sin(e.segment_yaw);
      const double along = ended.forward != 0 ? ended.forward * (c * dx + s * dy)
                                              : ended.lateral * (-s * dx + c * dy);
      const double cruise = ended.forward != 0 ? kCruiseForward : kCruiseLateral;
      e.metrics.walk_ratio += along / (cruise * e.segment_steps / kControlHz);
      ++e.metrics.walks;
    }
    e.segment_steps = 0;
    e.previous_moving = ended.moving();
    e.segment_x = b.x;
    e.segment_y = b.y;
    e.segment_yaw = b.yaw;
  }

  std::map<std::string, double> metrics() const override {
    ProtocolMetrics sum;
    for (const GaitEnv& e : envs_) {
      sum.stop_error_m += e.metrics.stop_error_m;
      sum.stops += e.metrics.stops;
      sum.yaw_drift_deg += e.metrics.yaw_drift_deg;
      sum.straight_segments += e.metrics.straight_segments;
      sum.walk_ratio += e.metrics.walk_ratio;
      sum.walks += e.metrics.walks;
      sum.falls += e.metrics.falls;
      sum.steps += e.metrics.steps;
    }
    const double hours = sum.steps / kControlHz / 3600.0;
    return {
        {"stop_error_m", sum.stops ? sum.stop_error_m / sum.stops : 0.0},
        {"stops", sum.stops},
        {"yaw_drift_deg", sum.straight_segments ? sum.yaw_drift_deg / sum.straight_segments : 0.0},
        {"straight_segments", sum.straight_segments},
        {"walk_ratio", sum.walks ? sum.walk_ratio / sum.walks : 0.0},
        {"walks", sum.walks},
        {"falls", sum.falls},
        {"simulated_hours", hours},
        {"falls_per_hour", hours > 0 ? sum.falls / hours : 0.0}};
  }

  void collect(RlStepResult& out) const {
    const std::size_t n = envs_.size();
    out.observations.resize(n * kGaitObservationDim);
    out.final_observations.resize(n * kGaitObservationDim);
    out.rewards.resize(n);
    out.terminated.resize(n);
    out.truncated.resize(n);
    std::array<double, kTermCount> sum{};
    for (std::size_t i = 0; i < n; ++i) {
      const GaitEnv& e = envs_[i];
      std::copy(e.observation.begin(), e.observation.end(),
                out.observations.begin() + static_cast<std::ptrdiff_t>(i * kGaitObservationDim));
      if (e.truncated) {
        std::copy(
            e.final_observation.begin(), e.final_observation.end(),
            out.final_observations.begin() + static_cast<std::ptrdiff_t>(i * kGaitObservationDim));
      }
      out.rewards[i] = e.reward;
      out.terminated[i] = e.terminated ? 1 : 0;
      out.truncated[i] = e.truncated ? 1 : 0;
      for (int k = 0; k < kTermCount; ++k) sum[k] += e.terms[k];
    }
    out.terms.clear();
    for (int k = 0; k < kTermCount; ++k) out.terms[kTermNames[k]] = sum[k] / static_cast<double>(n);
  }

  GaitKind kind_;
  int threads_;
  Weights weights_;
  std::shared_ptr<Model> model_;
  std::unique_ptr<LocoBody> body_;
  RlSpec spec_;
  std::vector<GaitEnv> envs_;
  std::uint64_t seed_ = 0;
  int phase_ = 1;
};

}  // namespace

std::unique_ptr<RlTask> make_gait_task(GaitKind kind, const RlOptions& options) {
  return std::make_unique<GaitTask>(kind, options);
}

}  // namespace vla::sim::loco
