#include "vla/runtime/session.h"

#include <algorithm>
#include <chrono>

#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/runtime/sim_robot.h"
#include "vla/runtime/tracing_source.h"
#include "vla/sim/world.h"

namespace vla::runtime {
namespace {

nlohmann::json percentiles_json(const Percentiles& p) {
  return {{"p50", p.p50}, {"p99", p.p99}, {"max", p.max}, {"mean", p.mean}, {"count", p.count}};
}

// Times in the status are episode-relative: the operator's clock is the episode, not uptime.
nlohmann::json interventions_json(const std::vector<Intervention>& list, double origin_s) {
  nlohmann::json out = nlohmann::json::array();
  for (const Intervention& i : list) {
    if (i.last_s < origin_s) continue;  // an earlier episode's
    out.push_back({{"time_s", i.time_s - origin_s},
                   {"last_s", i.last_s - origin_s},
                   {"kind", to_string(i.kind)},
                   {"reason", i.reason},
                   {"count", i.count}});
  }
  return out;
}

nlohmann::json counters_json(const SafetyCounters& c) {
  return {{"non_finite", c.non_finite},
          {"position_clamp", c.position_clamp},
          {"velocity_clamp", c.velocity_clamp},
          {"acceleration_clamp", c.acceleration_clamp},
          {"step_clamp", c.step_clamp},
          {"workspace", c.workspace},
          {"stale", c.stale},
          {"estop", c.estop},
          {"collision", c.collision},
          {"fall", c.fall},
          {"command_clamp", c.command_clamp},
          {"command_refused", c.command_refused},
          {"total", c.total()}};
}

// How an episode ended, the one rule status() and the history share: the robot's own end
// (success / step budget / the policy stopped short), else the latch's cause. Empty outcome:
// neither (still going, or cut short by the user).
struct Ending {
  std::string outcome, reason;
};
Ending robot_ending(const RobotStatus& r, int max_steps) {
  if (!r.episode_done) return {};
  if (r.success) return {"success", "reached the target"};
  // The robot ended at an object other than the episode's target (e.g. a free-text instruction
  // named another one): say which, so it is never a silent failure.
  if (!r.reached.empty() && r.reached != r.target) {
    return {"wrong_target", "reached the " + r.reached + ", not the episode's target " + r.target};
  }
  if (r.steps >= max_steps) {
    return {"timeout", "step budget (" + std::to_string(max_steps) + " steps) spent"};
  }
  return {"stopped", "the policy stopped short of the target"};
}
Ending latch_ending(const SafetySnapshot& safety) {
  if (!safety.latched) return {};
  // kEstop's name is "estop"; a latch without a recorded kind is the operator's too.
  return {safety.latch_kind ? to_string(*safety.latch_kind) : std::string("estop"),
          safety.latch_reason};
}

}  // namespace

nlohmann::json to_json(const EpisodeRecord& r) {
  return {{"episode", r.episode},         {"seed", r.seed},       {"target", r.target},
          {"instruction", r.instruction}, {"outcome", r.outcome}, {"reason", r.reason},
          {"success", r.success},         {"steps", r.steps},     {"sim_time_s", r.sim_time_s},
          {"wall_time_s", r.wall_time_s}};
}

std::string to_string(SessionState state) {
  switch (state) {
    case SessionState::kIdle:
      return "idle";
    case SessionState::kRunning:
      return "running";
    case SessionState::kEstopped:
      return "estopped";
    case SessionState::kHeld:
      return "held";
    case SessionState::kDone:
      return "done";
  }
  return "?";
}

nlohmann::json to_json(const SessionStatus& s) {
  nlohmann::json j;
  j["state"] = to_string(s.state);
  j["instruction"] = s.instruction;
  j["episode"] = s.episode;
  j["seed"] = s.seed;
  j["target"] = s.target;
  j["steps"] = s.steps;
  j["success"] = s.success;
  j["outcome"] = s.outcome;
  j["episode_time_s"] = s.episode_time_s;
  j["frame_id"] = s.frame_id;
  j["episodes_logged"] = s.episodes_logged;
  const RobotStatus& r = s.robot;
  j["robot"] = {{"time_s", r.time_s},
                {"state", r.state},
                {"position", r.position},
                {"velocity", r.velocity},
                {"collision", r.collision},
                {"fallen", r.fallen},
                {"episode_done", r.episode_done},
                {"success", r.success},
                {"reached", r.reached},
                {"steps", r.steps}};
  const ExecutorStatus& e = s.executor;
  j["executor"] = {{"running", e.running},
                   {"json_commands", e.json_commands},
                   {"episode_done", e.episode_done},
                   {"inference_paused", e.inference_paused},
                   {"control_ticks", e.control_ticks},
                   {"inference_calls", e.inference_calls},
                   {"latent_reuses", e.latent_reuses},
                   {"inference_errors", e.inference_errors},
                   {"last_error", e.last_error},
                   {"current_sequence", e.current_sequence},
                   {"chunks_accepted", e.chunks_accepted},
                   {"replies_discarded", e.replies_discarded},
                   {"chunks_rejected", e.chunks_rejected},
                   {"stopped", e.stopped},
                   {"stop_reason", e.stop_reason},
                   {"last_action", e.last_action},
                   {"faster_than_real_time", e.faster_than_real_time},
                   {"speedup", e.speedup}};
  j["simulated"] = s.simulated;
  j["chunk"] = {{"sequence", e.current_sequence},
                {"start_s", e.current_chunk_start_s},
                {"actions", e.current_chunk}};
  j["command"] = e.current_command;
  j["thought"] = e.thought;
  const LoopStatsSnapshot& c = e.control;
  j["loop"] = {{"target_period_s", c.target_period_s},
               {"ticks", c.ticks},
               {"overruns", c.overruns},
               {"rate_hz", c.rate_hz},
               {"period_s", percentiles_json(c.period_s)},
               {"jitter_s", percentiles_json(c.jitter_s)},
               {"observation_to_action_s", percentiles_json(c.latency_s)}};
  j["inference_latency_s"] = percentiles_json(e.inference_latency_s);
  const SafetySnapshot& safety = s.safety;
  const double origin = safety.episode_start_s;
  nlohmann::json groups = nlohmann::json::array();
  for (const InterventionGroup& g : safety.groups) {
    groups.push_back({{"kind", to_string(g.kind)},
                      {"count", g.count},
                      {"first_s", g.first_s - origin},
                      {"last_s", g.last_s - origin},
                      {"reason", g.last_reason},
                      {"latching", is_latching(g.kind)}});
  }
  j["safety"] = {{"state", safety_state(safety, s.time_s)},
                 {"latched", safety.latched},
                 {"latch_reason", safety.latch_reason},
                 {"held", safety.held},
                 {"stale", safety.stale},
                 {"counters", counters_json(safety.episode_counters)},
                 {"session_counters", counters_json(safety.counters)},
                 {"groups", groups},
                 {"pinned", interventions_json(safety.pinned, origin)},
                 {"recent", interventions_json(safety.recent, origin)}};
  j["source"] = {{"head", s.source.head},
                 {"horizon", s.source.horizon},
                 {"action_dim", s.source.action_dim},
                 {"dt_s", s.source.dt_s},
                 {"cameras", s.source.cameras},
                 {"image_width", s.source.image_width},
                 {"image_height", s.source.image_height},
                 {"state_dim", s.source.state_dim},
                 {"json_commands", s.source.json_commands}};
  return j;
}

nlohmann::json to_json(const std::vector<SessionCamera>& cameras) {
  nlohmann::json out = nlohmann::json::array();
  for (const SessionCamera& c : cameras) {
    out.push_back({{"name", c.name},
                   {"width", c.width},
                   {"height", c.height},
                   {"channels", c.channels},
                   {"policy_input", c.policy_input}});
  }
  return out;
}

Session::Session(RuntimeConfig config, std::shared_ptr<Robot> robot,
                 std::shared_ptr<ActionSource> source)
    : config_(std::move(config)), robot_(std::move(robot)), source_(std::move(source)) {
  config_.validate();
  if (!robot_ || !source_) throw_invalid_argument("session: robot and action source are required");
  info_ = source_->info();
  robot_->reset(config_.seed, config_.target);
  // The executor's source records every chunk in the trace (on the executor's clock).
  auto traced = std::make_shared<TracingSource>(
      source_, trace_, [this] { return executor_->now_s(); },
      [robot = robot_](const std::vector<std::vector<double>>& rows, double dt_s) {
        return robot->predicted_path(rows, dt_s);
      });
  executor_ = std::make_unique<Executor>(robot_, std::move(traced), config_.executor,
                                         config_.safety, config_.scheduler);
  executor_->set_tick_observer([this](const TickRecord& t) { on_tick(t); });
  executor_->new_episode();
  if (!config_.episode_log_dir.empty()) {
    nlohmann::json env_args = {{"env_name", config_.world},
                               {"source", "vla runtime"},
                               {"policy_head", info_.head},
                               {"runtime", config::to_json(config_)}};
    log_ = std::make_unique<EpisodeLog>(config_.episode_log_dir, std::move(env_args));
  }
  episode_ = 1;
  seed_ = config_.seed;
  target_ = config_.target;
  episode_start_s_ = executor_->now_s();
  episode_wall_start_ = std::chrono::steady_clock::now();
  executor_->safety().begin_episode(episode_start_s_);
  const sim::Features& features = config_.sim_world().features();
  if (features.actions.empty()) {
    trace_.set_layout({}, sim::ActionInterface::kTwist, features.state);
  } else {
    trace_.set_layout(features.actions.front().names, features.actions.front().interface,
                      features.state);
  }
  trace_.begin(episode_, episode_start_s_);
  frame_thread_ = std::thread([this] { frame_loop(); });
}

Session::~Session() {
  {
    std::lock_guard lock(frame_mutex_);
    frames_stop_ = true;
  }
  frame_wake_.notify_all();
  if (frame_thread_.joinable()) frame_thread_.join();
  std::lock_guard lock(mutex_);
  executor_->stop();
  try {
    finish_episode_locked();
  } catch (const std::exception& e) {
    log::error("session: writing the last episode failed: {}", e.what());
  }
}

std::string Session::camera_name() const {
  return info_.cameras.empty() ? std::string("front") : info_.cameras.front();
}

void Session::frame_loop() {
  const auto period = std::chrono::duration<double>(1.0 / config_.frame_hz);
  auto next = std::chrono::steady_clock::now();
  for (;;) {
    {
      std::unique_lock lock(frame_mutex_);
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      const auto now = std::chrono::steady_clock::now();
      if (next < now) next = now;  // fell behind: no burst
      if (frame_wake_.wait_until(lock, next, [this] { return frames_stop_; })) return;
    }
    try {
      Observation obs = robot_->observe();
      if (!obs.images.empty()) {
        // The trace keeps a few frames a second of the policy's camera, for the replay.
        const double now = executor_->now_s();
        std::optional<Image> kept;
        if (trace_.wants_frame(now)) {
          auto it = obs.images.find(camera_name());
          kept = it != obs.images.end() ? it->second : obs.images.begin()->second;
        }
        std::uint64_t id = 0;
        {
          std::lock_guard lock(frame_mutex_);
          frames_ = std::move(obs.images);
          id = ++frame_id_;
        }
        if (kept) trace_.offer_frame(id, *kept, now);
      }
      trace_.note_safety(executor_->safety().snapshot());
      if (episode_over_.exchange(false)) {
        std::lock_guard lock(mutex_);
        finish_episode_locked(/*robot_ended=*/true);
      }
    } catch (const std::exception& e) {
      log::error("session: camera frame failed: {}", e.what());
    }
  }
}

void Session::add_tick_listener(TickObserver listener) {
  std::lock_guard lock(listeners_mutex_);
  listeners_.push_back(std::move(listener));
}

void Session::on_tick(const TickRecord& tick) {
  trace_.record_tick(tick);  // its own short lock, never mutex_
  {
    std::lock_guard lock(listeners_mutex_);
    for (const TickObserver& listener : listeners_) {
      try {  // a failing listener must not cost the session its own bookkeeping below
        listener(tick);
      } catch (const std::exception& e) {
        log::error("session: tick listener failed: {}", e.what());
      }
    }
  }
  const std::int64_t n = ++ticks_;
  if (tick.robot.episode_done) episode_over_ = true;
  if (!log_ || (n % config_.log_every != 0 && !tick.robot.episode_done)) return;
  LoggedStep step;
  step.time_s = tick.time_s;
  step.robot_time_s = tick.robot.time_s;
  step.state = tick.robot.state;
  step.action = tick.action;
  step.action_text = tick.command;
  step.reward = tick.robot.success ? 1.0 : 0.0;
  step.done = tick.robot.episode_done;
  if (std::optional<Image> frame = latest_frame()) step.frame = std::move(*frame);
  log_->record(std::move(step));
}

void Session::finish_episode_locked(bool robot_ended) {
  const RobotStatus robot = robot_->status();
  // Only a started episode counts; a robot end seen late (after new_episode) is not this one's.
  if (!recorded_ && !instruction_.empty() && (!robot_ended || robot.episode_done)) {
    Ending ending = robot_ending(robot, config_.robot.max_steps);
    if (ending.outcome.empty()) ending = latch_ending(executor_->safety().snapshot());
    if (ending.outcome.empty()) ending = {"reset", "stopped by the user (new episode / reset)"};
    EpisodeRecord rec;
    rec.episode = episode_;
    rec.seed = seed_;
    rec.target = target_;
    rec.instruction = instruction_;
    rec.outcome = std::move(ending.outcome);
    rec.reason = std::move(ending.reason);
    rec.success = robot.episode_done && robot.success;
    rec.steps = robot.steps;
    rec.sim_time_s = robot.time_s;
    rec.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - episode_wall_start_)
            .count();
    recorded_ = true;
    std::lock_guard lock(history_mutex_);
    history_.push_back(std::move(rec));
    ++history_total_;
    while (history_.size() > kMaxEpisodeRecords) history_.pop_front();
  }
  if (robot_ended && !robot.episode_done) return;
  if (!log_ || !log_->active()) return;
  for (const Intervention& i : executor_->safety().snapshot().recent) {
    if (i.last_s >= episode_start_s_) log_->record_intervention(i);
  }
  log_->end(robot.success);
}

void Session::set_instruction(const std::string& text) {
  validate_instruction(text);
  std::lock_guard lock(mutex_);
  if (robot_->status().episode_done) {
    throw_invalid_argument("the episode is over; start a new episode before a new instruction");
  }
  instruction_ = text;
  executor_->set_instruction(text);
  trace_.note("instruction", text, executor_->now_s());
  executor_->safety().resume(executor_->now_s());  // Send is a start; a no-op while latched
  if (log_) {
    if (!log_->active()) {
      // The world's step-by-step interface ("twist" for nav, "joint_position" for the arm).
      const std::string interface =
          info_.json_commands
              ? "json"
              : sim::to_string(config_.sim_world().features().actions.front().interface);
      log_->begin(seed_, target_, interface, info_.json_commands ? 2 : info_.action_dim);
    }
    log_->set_instruction(text, executor_->now_s());
  }
  if (!executor_->running()) executor_->start();
  started_ = true;
}

void Session::estop(const std::string& reason) {
  executor_->safety().estop(reason.empty() ? std::string("operator e-stop") : reason,
                            executor_->now_s());
}

void Session::reset_estop() {
  executor_->safety().reset_estop(executor_->now_s());
}

void Session::start() {
  std::lock_guard lock(mutex_);
  if (robot_->status().episode_done) {
    throw_invalid_argument("the episode is over; start a new episode");
  }
  SafetyLayer& safety = executor_->safety();
  if (safety.latched()) {
    throw_invalid_argument("the e-stop is latched (" + safety.snapshot().latch_reason +
                           "); reset it before starting");
  }
  if (instruction_.empty()) throw_invalid_argument("send an instruction before starting");
  safety.resume(executor_->now_s());
  if (!executor_->running()) executor_->start();
  started_ = true;
}

void Session::set_faster_than_real_time(bool on) {
  executor_->set_faster_than_real_time(on);
}

void Session::new_episode(std::uint64_t seed, const std::string& target) {
  std::lock_guard lock(mutex_);
  const std::string next_target = target.empty() ? target_ : target;
  executor_->stop();
  finish_episode_locked();
  robot_->reset(seed, next_target);  // throws on an unknown target: the old episode stays
  executor_->new_episode();
  episode_over_ = false;
  instruction_.clear();
  started_ = false;
  recorded_ = false;
  ++episode_;
  seed_ = seed;
  target_ = next_target;
  episode_start_s_ = executor_->now_s();
  episode_wall_start_ = std::chrono::steady_clock::now();
  executor_->safety().begin_episode(episode_start_s_);
  trace_.begin(episode_, episode_start_s_);
}

SessionStatus Session::status() const {
  SessionStatus s;
  double episode_start = 0.0;
  {
    std::lock_guard lock(mutex_);
    episode_start = episode_start_s_;
    s.instruction = instruction_;
    s.episode = episode_;
    s.seed = seed_;
    s.target = target_;
    s.state = started_ ? SessionState::kRunning : SessionState::kIdle;
  }
  s.robot = robot_->status();
  s.simulated = robot_->simulated();
  s.executor = executor_->status();
  s.safety = executor_->safety().snapshot();
  s.source = info_;
  s.time_s = executor_->now_s();
  s.episode_time_s = s.time_s - episode_start;
  s.steps = s.robot.steps;
  s.success = s.robot.success;
  if (s.robot.episode_done) {
    s.state = SessionState::kDone;
    s.outcome = robot_ending(s.robot, config_.robot.max_steps).outcome;
  } else if (s.safety.latched) {
    s.state = SessionState::kEstopped;
    if (s.safety.latch_kind && *s.safety.latch_kind != InterventionKind::kEstop) {
      s.outcome = to_string(*s.safety.latch_kind);
    }
  } else if (s.safety.held && s.state == SessionState::kRunning) {
    s.state = SessionState::kHeld;
  }
  {
    std::lock_guard lock(frame_mutex_);
    s.frame_id = frame_id_;
  }
  s.episodes_logged = log_ ? log_->episodes_written() : 0;
  return s;
}

std::optional<Image> Session::latest_frame(std::uint64_t* frame_id) const {
  return latest_frame("", frame_id);
}

std::optional<Image> Session::latest_frame(const std::string& camera,
                                           std::uint64_t* frame_id) const {
  std::lock_guard lock(frame_mutex_);
  if (frame_id != nullptr) *frame_id = frame_id_;
  auto it = frames_.find(camera.empty() ? camera_name() : camera);
  // A robot without the policy's camera name still shows its picture (the first it has).
  if (it == frames_.end() && camera.empty()) it = frames_.begin();
  if (it == frames_.end()) return std::nullopt;
  return it->second;
}

std::vector<EpisodeRecord> Session::episodes(std::size_t* total) const {
  std::lock_guard lock(history_mutex_);
  if (total != nullptr) *total = history_total_;
  return {history_.begin(), history_.end()};
}

std::vector<SessionCamera> Session::cameras() const {
  std::vector<SessionCamera> out;
  // The cameras SimRobot renders: optional ones only where robot.extra_cameras asks for them.
  for (const sim::CameraFeature& c :
       config_.sim_world().rendered_cameras(config_.robot.extra_cameras)) {
    SessionCamera cam;
    cam.name = c.name;
    cam.width = config_.robot.image_width;  // SimRobot renders every camera at this size
    cam.height = config_.robot.image_height;
    cam.channels = c.channels;
    cam.policy_input =
        std::find(info_.cameras.begin(), info_.cameras.end(), c.name) != info_.cameras.end();
    out.push_back(std::move(cam));
  }
  return out;
}

nlohmann::json Session::scene() const {
  nlohmann::json j = robot_->scene();
  j["cameras"] = to_json(cameras());
  j["targets"] = config_.sim_world().targets();  // what a new episode may be asked for
  return j;
}

std::unique_ptr<Session> make_sim_session(const RuntimeConfig& config,
                                          std::shared_ptr<ActionSource> source) {
  config.validate();
  auto robot =
      std::make_shared<SimRobot>(config.sim_world(), config.robot, config.seed, config.target);
  return std::make_unique<Session>(config, std::move(robot), std::move(source));
}

}  // namespace vla::runtime
