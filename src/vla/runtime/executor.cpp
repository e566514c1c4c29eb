#include "vla/runtime/executor.h"

#include <cmath>

#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/core/rng.h"

namespace vla::runtime {

void ExecutorConfig::validate() const {
  if (!(control_hz > 0 && control_hz <= 1000)) {
    throw_bad_config("executor.control_hz must be in (0, 1000]");
  }
  if (!(request_below_s >= 0) || !std::isfinite(request_below_s)) {
    throw_bad_config("executor.request_below_s must be a finite number of seconds >= 0");
  }
  if (!(refresh_interval_s > 0) || !std::isfinite(refresh_interval_s)) {
    throw_bad_config("executor.refresh_interval_s must be a positive number of seconds");
  }
  if (latent_every_steps < 0) {
    throw_bad_config("executor.latent_every_steps must be >= 0 control ticks (0 = off)");
  }
  if (think_every_steps < 1) {
    throw_bad_config("executor.think_every_steps must be >= 1 control tick");
  }
  if (!(error_backoff_s >= 0) || !std::isfinite(error_backoff_s)) {
    throw_bad_config("executor.error_backoff_s must be a finite number of seconds >= 0");
  }
}

Executor::Executor(std::shared_ptr<Robot> robot, std::shared_ptr<ActionSource> source,
                   ExecutorConfig config, SafetyConfig safety, SchedulerConfig scheduler)
    : robot_(std::move(robot)),
      source_(std::move(source)),
      config_((config.validate(), config)),
      info_(source_ ? source_->info() : ActionSourceInfo{}),
      safety_(robot_ ? robot_->limits() : ActionLimits{}, 1.0 / config_.control_hz, safety),
      scheduler_(std::move(scheduler)),
      control_stats_(1.0 / config_.control_hz),
      inference_stats_(0.0),
      epoch_(std::chrono::steady_clock::now()) {
  if (!robot_ || !source_) throw_invalid_argument("executor: robot and action source are required");
  const int dim = safety_.limits().dim();
  if (!info_.json_commands && info_.action_dim != dim) {
    throw_invalid_argument("executor: the action source emits " + std::to_string(info_.action_dim) +
                           "-D actions, the robot takes " + std::to_string(dim) + "-D");
  }
  if (std::abs(robot_->control_period_s() * config_.control_hz - 1.0) > 1e-6) {
    log::warn(
        "executor: control at {} Hz but one robot step covers {} s; the robot's time will "
        "not follow the wall clock",
        config_.control_hz, robot_->control_period_s());
  }
  status_.json_commands = info_.json_commands;
}

Executor::~Executor() {
  stop();
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point epoch) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch).count();
}
}  // namespace

double Executor::now_s() const {
  return seconds_since(epoch_) + skipped_s_.load();
}

void Executor::set_faster_than_real_time(bool on) {
  if (on && !robot_->simulated()) {
    throw_invalid_argument(
        "faster than real time needs a simulated robot; this robot's clock is its own");
  }
  {
    std::lock_guard lock(mutex_);
    fast_ = on;
    status_.faster_than_real_time = on;
  }
  wake_.notify_all();
}

void Executor::start() {
  std::lock_guard lock(mutex_);
  if (running_.load()) return;
  stop_requested_ = false;
  request_in_flight_ = false;
  json_command_running_ = false;
  inbox_.reset();
  safety_.restart(robot_->hold_action(), now_s());
  running_ = true;
  status_.running = true;
  inference_thread_ = std::thread([this] { inference_loop(); });
  control_thread_ = std::thread([this] { control_loop(); });
}

void Executor::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!running_.load()) return;
    stop_requested_ = true;
  }
  wake_.notify_all();
  if (inference_thread_.joinable()) inference_thread_.join();
  if (control_thread_.joinable()) control_thread_.join();
  // Leave the robot at rest (bounded: a robot that never reports rest gets 2 s of braking).
  const int periods = static_cast<int>(std::ceil(2.0 * config_.control_hz));
  try {
    for (int i = 0; i < periods; ++i) {
      const RobotStatus st = robot_->status();
      bool moving = false;
      for (double v : st.velocity) moving = moving || std::abs(v) > 1e-6;
      if (!moving || st.episode_done) break;
      robot_->stop();
    }
  } catch (const std::exception& e) {
    log::error("executor: stopping the robot failed: {}", e.what());
  }
  std::lock_guard lock(mutex_);
  running_ = false;
  status_.running = false;
  status_.stopped = true;
  status_.stop_reason = "executor stopped";
}

void Executor::set_instruction(const std::string& instruction) {
  validate_instruction(instruction);
  {
    std::lock_guard lock(mutex_);
    instruction_ = instruction;
  }
  wake_.notify_all();
}

std::string Executor::instruction() const {
  std::lock_guard lock(mutex_);
  return instruction_;
}

void Executor::set_inference_paused(bool paused) {
  {
    std::lock_guard lock(mutex_);
    paused_ = paused;
    status_.inference_paused = paused;
  }
  wake_.notify_all();
}

void Executor::set_tick_observer(TickObserver observer) {
  std::lock_guard lock(mutex_);
  if (running_.load()) throw_invalid_argument("executor: set the tick observer before start()");
  observer_ = std::move(observer);
}

void Executor::new_episode() {
  std::lock_guard lock(mutex_);
  if (running_.load()) throw_invalid_argument("executor: new_episode() needs the executor stopped");
  scheduler_.clear();
  ++episode_;
  status_.thought.clear();
  safety_.set_limits(robot_->limits());
  safety_.restart(robot_->hold_action(), now_s());
  control_stats_.reset();
  inbox_.reset();
  newest_observed_s_ = queued_until_s_ = -1e300;
  episode_wall0_s_ = seconds_since(epoch_);
  episode_clock0_s_ = episode_wall0_s_ + skipped_s_.load();  // the same reading: see status()
  const bool json = status_.json_commands;
  const std::int64_t calls = status_.inference_calls, errors = status_.inference_errors;
  status_ = ExecutorStatus{};
  status_.json_commands = json;
  status_.inference_calls = calls;
  status_.inference_errors = errors;
  status_.inference_paused = paused_;
  status_.faster_than_real_time = fast_;
}

ExecutorStatus Executor::status() const {
  ExecutorStatus s;
  double wall0 = 0.0, clock0 = 0.0;
  {
    std::lock_guard lock(mutex_);
    s = status_;
    wall0 = episode_wall0_s_;
    clock0 = episode_clock0_s_;
  }
  s.running = running_.load();
  s.control = control_stats_.snapshot();
  s.inference_latency_s = inference_stats_.snapshot().latency_s;
  // One wall reading for both: in real time the ratio is exactly 1 (two readings would make it
  // a hair above, which a check for "ran ahead" could mistake for skipping).
  const double wall_now = seconds_since(epoch_);
  const double wall = wall_now - wall0;
  if (wall > 0.05) s.speedup = (wall_now + skipped_s_.load() - clock0) / wall;
  return s;
}

bool Executor::want_request(double now) const {
  if (stop_requested_ || paused_ || request_in_flight_ || inbox_ || instruction_.empty() ||
      status_.episode_done || safety_.stopped()) {
    return false;
  }
  if (info_.json_commands) return !json_command_running_;
  return queued_until_s_ - now < config_.request_below_s ||
         now - newest_observed_s_ >= config_.refresh_interval_s;
}

bool Executor::sleep_until(double t_s) {
  std::unique_lock lock(mutex_);
  // Faster than real time: skip the wait unless inference is wanted or running (then wait on
  // the wall clock, and skip the rest as soon as the reply is in).
  // Only while an episode runs: idle, over, paused or latched, the loop keeps the wall's pace
  // rather than spinning a core.
  auto may_skip = [this] {
    return fast_ && !paused_ && !instruction_.empty() && !status_.episode_done &&
           !safety_.stopped() && !request_in_flight_ && !want_request(now_s());
  };
  for (;;) {
    if (stop_requested_) return false;
    const double now = now_s();
    if (now >= t_s) return true;
    if (may_skip()) {
      skipped_s_ = skipped_s_.load() + (t_s - now);
      lock.unlock();
      wake_.notify_all();  // the inference thread judges want_request on the new time
      return true;
    }
    const auto deadline = epoch_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                       std::chrono::duration<double>(t_s - skipped_s_.load()));
    if (wake_.wait_until(lock, deadline, [&] { return stop_requested_ || may_skip(); })) {
      continue;  // stopped, or inference is done: decide again
    }
    return true;
  }
}

void Executor::inference_loop() {
  // Polling at a fraction of a control period bounds how late a request starts; the condition
  // variable wakes it early on new instructions, consumed replies and stop().
  const auto poll = std::chrono::duration<double>(0.25 / config_.control_hz);
  // Think: the cached answer, the instruction and episode it answered and when (executor time).
  Thought cache;
  Latent latent;
  const double think_period_s = static_cast<double>(config_.think_every_steps) / config_.control_hz;
  const double latent_period_s =
      static_cast<double>(config_.latent_every_steps) / config_.control_hz;
  for (;;) {
    ActionRequest request;
    std::uint64_t episode = 0;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, poll, [&] { return stop_requested_ || want_request(now_s()); });
      if (stop_requested_) return;
      if (!want_request(now_s())) continue;
      request_in_flight_ = true;
      request.sequence = ++next_sequence_;
      request.seed = mix_seed(config_.seed, request.sequence);
      request.observation.instruction = instruction_;
      episode = episode_;
      request.think = config_.think;
      if (config_.think && cache.episode == episode && cache.instruction == instruction_ &&
          now_s() - cache.at_s < think_period_s) {
        request.thought = cache.text;
      }
      request.cache_latent = config_.latent_every_steps > 0;
      // Reused only with the thought it was encoded with (a new answer is a new prefix).
      if (request.cache_latent && latent.episode == episode && latent.instruction == instruction_ &&
          latent.thought == request.thought && now_s() - latent.at_s < latent_period_s) {
        request.latent = latent.handle;
      }
    }
    ActionReply reply;
    double observed = 0.0;
    std::string error;
    try {
      const std::string instruction = std::move(request.observation.instruction);
      observed = now_s();
      request.observation = robot_->observe();
      request.observation.instruction = instruction;
      reply = source_->infer(request);
    } catch (const std::exception& e) {
      error = e.what();
    }
    {
      std::lock_guard lock(mutex_);
      request_in_flight_ = false;
      if (error.empty()) {
        if (reply.thought_fresh) {
          cache = {reply.thought, request.observation.instruction, episode, observed};
        }
        if (reply.latent && reply.latent_fresh) {
          latent = {reply.latent, request.observation.instruction,
                    config_.think ? reply.thought : std::string(), episode, observed};
        } else if (reply.latent) {
          ++status_.latent_reuses;
        }
        if (episode == episode_) status_.thought = reply.thought;
        ++status_.inference_calls;
        inbox_ = Pending{std::move(reply), observed};
        inference_stats_.record_latency(inbox_->reply.latency_s);
      } else {
        ++status_.inference_errors;
        status_.last_error = error;
      }
    }
    wake_.notify_all();  // a control thread waiting out the inference may skip ahead again
    if (!error.empty()) {
      // The control thread keeps running: without fresh chunks the stale timeout stops the robot.
      log::error("executor: inference failed: {}", error);
      if (!sleep_until(now_s() + config_.error_backoff_s)) return;
    }
  }
}

std::optional<Executor::Pending> Executor::take_reply() {
  std::optional<Pending> p;
  {
    std::lock_guard lock(mutex_);
    p.swap(inbox_);
  }
  if (p) wake_.notify_all();  // the inference thread may ask again
  return p;
}

void Executor::finish_tick(const TickRecord& record) {
  TickObserver observer;
  {
    std::lock_guard lock(mutex_);
    ++status_.control_ticks;
    status_.stopped = record.stopped;
    status_.stop_reason = record.stop_reason;
    if (!record.stopped) status_.last_action = record.action;
    if (record.robot.episode_done) status_.episode_done = true;
    observer = observer_;
  }
  if (observer) {
    try {
      observer(record);
    } catch (const std::exception& e) {
      log::error("executor: tick observer failed: {}", e.what());
    }
  }
}

void Executor::control_loop() {
  const double period = 1.0 / config_.control_hz;
  double next = now_s();
  for (;;) {
    next += period;
    if (!sleep_until(next)) break;
    const double start = now_s();
    control_stats_.record_tick(start);
    try {
      if (info_.json_commands) {
        json_tick(start, next);
      } else {
        continuous_tick(start);
      }
    } catch (const std::exception& e) {
      // A robot that throws is a robot we cannot trust to move: latch.
      log::error("executor: control tick failed: {}", e.what());
      safety_.estop(std::string("robot error: ") + e.what(), now_s());
    }
    const double end = now_s();
    if (end > next + period) {
      control_stats_.record_overrun();
      next = end;  // skip the missed ticks instead of bursting to catch up
    }
  }
}

void Executor::continuous_tick(double now) {
  bool fresh = false;
  double observed = 0.0;
  if (std::optional<Pending> p = take_reply()) {
    ActionReply& r = p->reply;
    std::lock_guard lock(mutex_);
    if (scheduler_.is_stale(r.sequence)) {
      scheduler_.offer(Chunk{r.sequence, p->observed_s, r.dt_s, {}}, now);  // counts it
      status_.replies_discarded = scheduler_.discarded();
    } else if (!safety_.admit_chunk(r.actions, now)) {
      ++status_.chunks_rejected;
    } else {
      Chunk c{r.sequence, p->observed_s, r.dt_s, std::move(r.actions)};
      if (scheduler_.offer(std::move(c), now) == OfferResult::kAccepted) {
        const Chunk* newest = scheduler_.newest();
        newest_observed_s_ = newest->start_s;
        queued_until_s_ = newest->end_s();
        status_.current_sequence = newest->sequence;
        status_.current_chunk = newest->actions;
        status_.current_chunk_start_s = newest->start_s;
        status_.chunks_accepted = scheduler_.accepted();
        fresh = true;
        observed = newest->start_s;
      } else {
        ++status_.chunks_rejected;
      }
    }
  }
  TickRecord record;
  record.time_s = now;
  record.robot = robot_->status();
  if (record.robot.episode_done) {
    record.stopped = true;
    record.stop_reason = "episode over";
    robot_->stop();
    finish_tick(record);
    return;
  }
  const std::optional<std::vector<double>> desired = scheduler_.action_at(now);
  const SafetyDecision d = safety_.filter(desired, record.robot, now);
  if (d.stop) {
    robot_->stop();
    record.stopped = true;
    record.stop_reason = d.reason;
  } else {
    robot_->apply(d.action);
    record.action = d.action;
    if (fresh) control_stats_.record_latency(now_s() - observed);
  }
  finish_tick(record);
}

void Executor::json_tick(double now, double& next_tick) {
  TickRecord record;
  record.time_s = now;
  record.robot = robot_->status();
  record.stopped = true;
  if (record.robot.episode_done) {
    record.stop_reason = "episode over";
    finish_tick(record);
    return;
  }
  if (safety_.check_status(record.robot, now)) {
    robot_->stop();
    record.stop_reason = safety_.snapshot().latch_reason;
    finish_tick(record);
    return;
  }
  std::optional<Pending> p = take_reply();
  if (!p || (last_command_sequence_ != 0 && p->reply.sequence <= last_command_sequence_)) {
    if (p) {
      std::lock_guard lock(mutex_);
      ++status_.replies_discarded;
    }
    record.stop_reason = "waiting for a command";
    finish_tick(record);
    return;
  }
  last_command_sequence_ = p->reply.sequence;
  const CommandCheck check = safety_.check_command(p->reply.command_text, now);
  if (!check.allowed) {
    {
      std::lock_guard lock(mutex_);
      ++status_.chunks_rejected;
    }
    record.stop_reason = check.reason;
    finish_tick(record);
    return;
  }
  std::vector<double> signature =
      p->reply.actions.empty() ? std::vector<double>{} : p->reply.actions.front();
  {
    std::lock_guard lock(mutex_);
    json_command_running_ = true;
    status_.current_command = check.command;
    status_.current_sequence = p->reply.sequence;
    status_.current_chunk = p->reply.actions;
    status_.current_chunk_start_s = p->observed_s;
    ++status_.chunks_accepted;
  }
  control_stats_.record_latency(now_s() - p->observed_s);
  const double period = 1.0 / config_.control_hz;
  // The robot calls back once per control period: pace it in real time, watch the latch.
  const CommandOutcome outcome = robot_->execute_command(check.command, [&](const RobotStatus& s) {
    TickRecord r;
    r.time_s = now_s();
    r.robot = s;
    r.command = check.command;
    r.action = signature;
    const bool latched = safety_.check_status(s, r.time_s);
    r.stopped = latched;
    if (latched) r.stop_reason = safety_.snapshot().latch_reason;
    finish_tick(r);
    if (latched) return false;
    if (now_s() > next_tick + period) control_stats_.record_overrun();
    next_tick += period;
    if (!sleep_until(next_tick)) return false;
    control_stats_.record_tick(now_s());
    return true;
  });
  {
    std::lock_guard lock(mutex_);
    json_command_running_ = false;
  }
  wake_.notify_all();
  if (!outcome.executed) log::warn("executor: command not executed: {}", outcome.reason);
  const RobotStatus after = robot_->status();
  safety_.check_status(after, now_s());
  if (!after.episode_done) safety_.mark_fresh(now_s());
  TickRecord last;
  last.time_s = now_s();
  last.robot = after;
  last.command = check.command;
  last.stopped = true;
  last.stop_reason = outcome.completed ? "command completed" : outcome.reason;
  finish_tick(last);
}

}  // namespace vla::runtime
