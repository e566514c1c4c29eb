#include "vla/runtime/session_recorder.h"

#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/runtime/episode_log.h"
#include "vla/runtime/session.h"

namespace vla::runtime {

std::string to_string(RecorderState state) {
  switch (state) {
    case RecorderState::kIdle:
      return "idle";
    case RecorderState::kRecording:
      return "recording";
    case RecorderState::kStopped:
      return "stopped";
  }
  return "?";
}

nlohmann::json to_json(const RecorderStatus& s) {
  return {{"state", to_string(s.state)},
          {"instruction", s.instruction},
          {"stop_reason", s.stop_reason},
          {"samples", s.samples},
          {"frames", s.frames},
          {"duration_s", s.duration_s},
          {"rate_hz", s.rate_hz},
          {"success", s.success},
          {"episodes_kept", s.episodes_kept},
          {"last_kept", s.last_kept},
          {"last_kept_samples", s.last_kept_samples},
          {"dataset_episodes", s.dataset_episodes},
          {"dir", s.dir}};
}

SessionRecorder::SessionRecorder(RecorderSpec spec) : spec_(std::move(spec)) {
  if (spec_.action_dim <= 0) throw_invalid_argument("episode recorder: action_dim must be > 0");
  if (spec_.max_samples <= 0) throw_invalid_argument("episode recorder: max_samples must be > 0");
  log_ = std::make_unique<EpisodeLog>(spec_.dir, spec_.env_args);
}

SessionRecorder::~SessionRecorder() = default;

void SessionRecorder::start(const std::string& instruction, std::uint64_t seed,
                            const std::string& target) {
  validate_instruction(instruction);
  std::lock_guard control(control_mutex_);
  {
    std::lock_guard lock(mutex_);
    if (state_ == RecorderState::kRecording) throw_invalid_argument("already recording");
    if (state_ == RecorderState::kStopped) {
      throw_invalid_argument("keep or discard the recorded episode (" + std::to_string(samples_) +
                             " samples) before starting another");
    }
  }
  log_->begin(seed, target, spec_.action_interface, spec_.action_dim);
  log_->set_instruction(instruction, 0.0);
  std::lock_guard lock(mutex_);
  state_ = RecorderState::kRecording;
  instruction_ = instruction;
  stop_reason_.clear();
  samples_ = frames_ = 0;
  first_s_ = last_s_ = 0.0;
  last_steps_ = -1;
  success_ = false;
  last_frame_id_ = 0;
  last_action_.clear();
}

void SessionRecorder::stop() {
  std::lock_guard control(control_mutex_);
  std::lock_guard lock(mutex_);
  if (state_ != RecorderState::kRecording) throw_invalid_argument("not recording");
  state_ = RecorderState::kStopped;
  stop_reason_ = "operator";
}

int SessionRecorder::keep() {
  std::lock_guard control(control_mutex_);
  bool success = false;
  int samples = 0;
  {
    std::lock_guard lock(mutex_);
    if (state_ == RecorderState::kIdle) throw_invalid_argument("nothing recorded to keep");
    if (state_ == RecorderState::kRecording) {
      state_ = RecorderState::kStopped;
      stop_reason_ = "operator";
    }
    if (samples_ == 0) {
      throw_invalid_argument("the recording has no samples yet (is the robot running?)");
    }
    success = success_;
    samples = samples_;
  }
  // The capture is stopped, so the control thread no longer touches the log while it writes.
  const int index = log_->end(success);
  std::lock_guard lock(mutex_);
  state_ = RecorderState::kIdle;
  samples_ = frames_ = 0;
  if (index < 0) {
    throw Error(ErrorCategory::kIo, "writing the episode to " + spec_.dir.string() +
                                        " failed (the server log says why); it is lost, the "
                                        "episodes kept before are intact");
  }
  ++episodes_kept_;
  last_kept_ = index;
  last_kept_samples_ = samples;
  return index;
}

void SessionRecorder::discard() {
  std::lock_guard control(control_mutex_);
  {
    std::lock_guard lock(mutex_);
    state_ = RecorderState::kIdle;
    samples_ = frames_ = 0;
    stop_reason_ = "discarded";
  }
  log_->discard();
}

RecorderStatus SessionRecorder::status() const {
  RecorderStatus s;
  {
    std::lock_guard lock(mutex_);
    s.state = state_;
    s.instruction = instruction_;
    s.stop_reason = stop_reason_;
    s.samples = samples_;
    s.frames = frames_;
    s.duration_s = samples_ > 1 ? last_s_ - first_s_ : 0.0;
    s.rate_hz = s.duration_s > 0 ? (samples_ - 1) / s.duration_s : 0.0;
    s.success = success_;
    s.episodes_kept = episodes_kept_;
    s.last_kept = last_kept_;
    s.last_kept_samples = last_kept_samples_;
  }
  s.dataset_episodes = log_->episodes_written();
  s.dir = spec_.dir.string();
  return s;
}

void SessionRecorder::on_tick(const TickRecord& tick, const FrameSource& frame) {
  std::lock_guard lock(mutex_);
  if (state_ != RecorderState::kRecording) return;
  if (tick.robot.steps < last_steps_) {  // reset under us: the next samples are another episode
    state_ = RecorderState::kStopped;
    stop_reason_ = "the robot was reset (new episode)";
    return;
  }
  last_steps_ = tick.robot.steps;
  LoggedStep step;
  step.time_s = tick.time_s;
  step.robot_time_s = tick.robot.time_s;
  step.state = tick.robot.state;
  if (!tick.action.empty()) {
    step.action = tick.action;
    last_action_ = tick.action;
  } else if (spec_.position_actions && !last_action_.empty()) {
    step.action = last_action_;  // stopped: a position robot holds its last target
  }
  step.action_text = tick.command;
  step.done = tick.robot.episode_done;
  step.reward = tick.robot.success ? 1.0 : 0.0;
  std::uint64_t id = 0;
  if (frame) {
    std::optional<Image> image = frame(&id);
    // Only a new frame is stored; EpisodeLog repeats the previous one for the others.
    if (image && id != last_frame_id_) {
      step.frame = std::move(*image);
      last_frame_id_ = id;
      ++frames_;
    }
  }
  log_->record(std::move(step));
  if (samples_ == 0) first_s_ = tick.time_s;
  last_s_ = tick.time_s;
  ++samples_;
  success_ = tick.robot.success;
  if (tick.robot.episode_done) {
    state_ = RecorderState::kStopped;
    stop_reason_ = tick.robot.success ? "episode over (success)" : "episode over";
  } else if (samples_ >= spec_.max_samples) {
    state_ = RecorderState::kStopped;
    stop_reason_ = "sample limit (" + std::to_string(spec_.max_samples) + ") reached";
  }
}

void attach_recorder(Session& session, std::shared_ptr<SessionRecorder> recorder) {
  Session* s = &session;  // the session calls its own listeners: it outlives every call
  session.add_tick_listener([s, recorder](const TickRecord& tick) {
    recorder->on_tick(tick, [s](std::uint64_t* id) { return s->latest_frame(id); });
  });
}

}  // namespace vla::runtime
