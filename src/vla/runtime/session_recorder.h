// SessionRecorder: operator-controlled recording of demonstrations (start / stop / keep /
// discard) into the project's episode dataset (data/episode_dataset.h, through EpisodeLog), fed
// by a Session's control ticks — so it records whatever drives the session (the browser's
// teleop, a policy) on whatever robot it drives (SimRobot, a ROS 2 robot), at the control rate.
//
// One sample per control tick while recording: the robot's state before the tick, the action
// the safety layer let through (what reached the robot, clamps included; while the robot was
// stopped, zeros for rate interfaces and the last applied action for position ones), the camera
// frame current at that tick (the session renders at frame_hz; samples between two frames repeat
// the earlier one), reward 1 on success, done on the last. The robot reporting its episode over
// ends the capture (the success is kept); a robot reset (new episode) or the sample limit stops
// it too. Nothing reaches the disk before keep(); a kept episode is appended atomically, so a
// later discard, a crash or a failed write never touches the episodes already kept.
// Thread-safe: the control thread calls on_tick while HTTP handlers start, stop, keep.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vla/core/image.h"
#include "vla/runtime/executor.h"

namespace vla::runtime {

class EpisodeLog;
class Session;

// 3 minutes at 50 Hz: frames are held in memory until keep.
inline constexpr int kMaxRecordedSamples = 9000;

enum class RecorderState { kIdle, kRecording, kStopped };
std::string to_string(RecorderState state);  // "idle" | "recording" | "stopped"

struct RecorderStatus {
  RecorderState state = RecorderState::kIdle;
  std::string instruction;
  std::string stop_reason;  // why the capture stopped: "operator", "episode over", ...
  int samples = 0;          // of the episode being recorded (not yet written)
  int frames = 0;           // distinct camera frames among them
  double duration_s = 0.0;  // executor time from its first sample to its last
  double rate_hz = 0.0;     // samples per second over that time (the control rate when none
                            // is missed)
  bool success = false;     // the robot reported success
  int episodes_kept = 0;    // by this recorder
  int last_kept = -1;       // dataset index of the last one kept
  int last_kept_samples = 0;
  int dataset_episodes = 0;  // in the dataset directory, earlier runs included
  std::string dir;
};
nlohmann::json to_json(const RecorderStatus& status);

struct RecorderSpec {
  std::filesystem::path dir;     // the episode dataset (created if missing)
  nlohmann::json env_args;       // the dataset's env_args when it is created
  std::string action_interface;  // of the recorded actions ("twist", "joint_position")
  int action_dim = 0;
  bool position_actions = false;  // stopped ticks repeat the last action instead of zeros
  int max_samples = kMaxRecordedSamples;
};

class SessionRecorder {
 public:
  explicit SessionRecorder(RecorderSpec spec);
  ~SessionRecorder();

  // Starts capturing under `instruction` (validate_instruction). Throws vla::Error (invalid
  // argument) while recording, or while a stopped episode waits for keep or discard.
  void start(const std::string& instruction, std::uint64_t seed, const std::string& target);
  // Stops capturing; the samples wait for keep() or discard(). Throws when not recording.
  void stop();
  // Stops if needed and appends the episode to the dataset; returns its index. Throws vla::Error
  // (invalid argument) when there is nothing to keep, (I/O) when the write fails.
  int keep();
  // Drops the episode being recorded or waiting; a no-op when idle.
  void discard();
  RecorderStatus status() const;

  // The session's tick listener. `frame` (called only while recording) returns the newest
  // camera frame and its id.
  using FrameSource = std::function<std::optional<Image>(std::uint64_t* frame_id)>;
  void on_tick(const TickRecord& tick, const FrameSource& frame);

 private:
  RecorderSpec spec_;
  std::unique_ptr<EpisodeLog> log_;
  std::mutex control_mutex_;  // start / stop / keep / discard, one at a time (keep writes)

  mutable std::mutex mutex_;  // the capture state below; never held while writing
  RecorderState state_ = RecorderState::kIdle;
  std::string instruction_, stop_reason_;
  int samples_ = 0, frames_ = 0, episodes_kept_ = 0, last_kept_ = -1, last_kept_samples_ = 0;
  double first_s_ = 0.0, last_s_ = 0.0;
  int last_steps_ = -1;
  bool success_ = false;
  std::uint64_t last_frame_id_ = 0;
  std::vector<double> last_action_;
};

// Feeds `recorder` from every control tick of `session` (Session::add_tick_listener), frames
// from Session::latest_frame.
void attach_recorder(Session& session, std::shared_ptr<SessionRecorder> recorder);

}  // namespace vla::runtime
