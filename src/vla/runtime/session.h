// Session: the facade the server (and `vla serve`) uses — owns a Robot, an ActionSource and the
// Executor, plus the camera stream and the episode log.
//
// States: idle (no instruction yet, or a new episode) → running (set_instruction) → done (the
// robot reports the episode over) ; estopped whenever the safety layer is latched (e-stop,
// collision, fall, workspace) until reset_estop(), then held — still stopped, steps do not
// advance — until start() or a new instruction: a reset never restarts motion by itself.
// Safety counters, groups and pinned events are per episode; the status carries the episode
// clock so times can be shown relative to the episode. Camera frames are rendered by the session's
// own thread at frame_hz, whatever the number of viewers: every camera of one observation at once
// (one frame id for all); latest_frame() hands out the newest, cameras() says which exist.
// Every method is thread-safe (concurrent HTTP handlers); none blocks for longer than a stop of
// the executor (new_episode) or one frame copy.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "vla/core/image.h"
#include "vla/runtime/action_source.h"
#include "vla/runtime/episode_log.h"
#include "vla/runtime/episode_trace.h"
#include "vla/runtime/executor.h"
#include "vla/runtime/robot.h"
#include "vla/runtime/runtime_config.h"
#include "vla/runtime/safety.h"

namespace vla::runtime {

enum class SessionState { kIdle, kRunning, kEstopped, kHeld, kDone };
// "idle" | "running" | "estopped" | "held" | "done"
std::string to_string(SessionState state);

struct SessionStatus {
  SessionState state = SessionState::kIdle;
  std::string instruction;
  std::int64_t episode = 0;  // episodes started in this session, from 1
  std::uint64_t seed = 0;
  std::string target;
  int steps = 0;  // robot control periods this episode
  bool success = false;
  // How the episode ended: "" while it goes on; "success", "timeout" (step budget spent),
  // "stopped" (the policy stopped short), "wrong_target" (it ended at another object,
  // RobotStatus::reached) once the robot reports it over; "collision", "fall",
  // "workspace" while such a fault latches the robot.
  std::string outcome;
  double time_s = 0.0;          // executor clock when the status was taken
  double episode_time_s = 0.0;  // seconds since the episode began (time_s - its start)
  RobotStatus robot;
  ExecutorStatus executor;  // chunk / command, loop stats, inference latency
  bool simulated = false;   // Robot::simulated(): faster than real time is possible
  SafetySnapshot safety;    // counters, recent interventions, latch
  ActionSourceInfo source;
  std::uint64_t frame_id = 0;
  int episodes_logged = 0;
};
nlohmann::json to_json(const SessionStatus& status);

// One finished episode of this session (Session::episodes). Recorded where the session already
// ends an episode: the robot reports it over (outcome as SessionStatus::outcome: "success",
// "timeout", "stopped"), or new_episode() / the session's end cut a started one short
// ("collision", "fall", "workspace", "estop" while such a latch holds; else "reset": stopped by
// the user). Episodes that never got an instruction are not recorded.
struct EpisodeRecord {
  std::int64_t episode = 0;
  std::uint64_t seed = 0;
  std::string target;
  std::string instruction;  // the last one the episode ran under
  std::string outcome;
  std::string reason;  // in words: "reached the target", "step budget (N steps) spent", ...
  bool success = false;
  int steps = 0;
  double sim_time_s = 0.0;   // the robot's clock at the end (seconds since its reset)
  double wall_time_s = 0.0;  // wall seconds from the episode's start to its end (less than the
                             // executor's while it runs faster than real time)
};
nlohmann::json to_json(const EpisodeRecord& record);
inline constexpr std::size_t kMaxEpisodeRecords = 1000;  // the oldest are dropped beyond this

// One camera the session streams: a camera the world declares (sim::World::features(), the
// optional ones left out), at the size the robot renders it.
struct SessionCamera {
  std::string name;  // Observation::images key ("front", "overhead")
  int width = 0, height = 0;
  int channels = 3;
  bool policy_input = false;  // the policy reads it (ActionSourceInfo::cameras)
};
// [{"name", "width", "height", "channels", "policy_input"}, ...]
nlohmann::json to_json(const std::vector<SessionCamera>& cameras);

class Session {
 public:
  // Validates `config`; resets the robot to (config.seed, config.target).
  Session(RuntimeConfig config, std::shared_ptr<Robot> robot, std::shared_ptr<ActionSource> source);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Validated (validate_instruction; vla::Error otherwise). Starts the episode or changes the
  // running one's instruction. Throws vla::Error (invalid argument) when the episode is done.
  void set_instruction(const std::string& text);
  void estop(const std::string& reason);
  // Releases the latch into the held state: the robot stays stopped until start().
  void reset_estop();
  // The operator's start after a reset: motion resumes. Throws vla::Error (invalid argument)
  // while latched, when the episode is over, or before any instruction.
  void start();
  // Stops the executor, writes the logged episode, resets the robot; back to idle. The e-stop
  // latch stays as it was. `target` empty = keep the current one.
  void new_episode(std::uint64_t seed, const std::string& target = "");
  // Executor::set_faster_than_real_time: simulated robots only (vla::Error otherwise). Stays
  // set across episodes.
  void set_faster_than_real_time(bool on);
  // Another observer of every control tick (the teleop recorder, session_recorder.h), called on
  // the control thread; what it throws is logged. It must be quick and must not call methods
  // that take the session's state lock (latest_frame() is fine; status() is not while
  // new_episode() stops the executor).
  void add_tick_listener(TickObserver listener);

  SessionStatus status() const;
  // The newest frame of the policy's (first) camera and its id (ids grow by one per rendered
  // observation); nullopt before the first frame.
  std::optional<Image> latest_frame(std::uint64_t* frame_id = nullptr) const;
  // The same for camera `camera` ("" = the policy's); nullopt before its first frame or for a
  // camera the robot does not deliver (cameras() lists those that exist).
  std::optional<Image> latest_frame(const std::string& camera, std::uint64_t* frame_id) const;
  // Finished episodes, oldest first, at most kMaxEpisodeRecords; `total` (optional) gets how
  // many were recorded in all (dropped ones included).
  std::vector<EpisodeRecord> episodes(std::size_t* total = nullptr) const;
  // The world's cameras in its order, the policy's input marked.
  std::vector<SessionCamera> cameras() const;
  // The robot's scene (Robot::scene) with "cameras": to_json(cameras()).
  nlohmann::json scene() const;

  std::shared_ptr<ActionSource> source() const { return source_; }
  std::shared_ptr<Robot> robot() const { return robot_; }
  // This episode's ticks, chunks, events and frames (the console's plots and replay).
  const EpisodeTrace& trace() const { return trace_; }
  const RuntimeConfig& config() const { return config_; }

 private:
  void frame_loop();
  void on_tick(const TickRecord& tick);
  // Writes the episode log and records the episode in the history. `robot_ended`: called
  // because the robot reported the episode over (recorded only if it still says so).
  void finish_episode_locked(bool robot_ended = false);
  std::string camera_name() const;

  RuntimeConfig config_;
  std::shared_ptr<Robot> robot_;
  std::shared_ptr<ActionSource> source_;
  ActionSourceInfo info_;
  EpisodeTrace trace_;  // before executor_: its observer and source write here until it stops
  std::unique_ptr<Executor> executor_;
  std::unique_ptr<EpisodeLog> log_;

  mutable std::mutex mutex_;  // session state below
  std::string instruction_;
  std::int64_t episode_ = 0;
  std::uint64_t seed_ = 0;
  std::string target_;
  bool started_ = false;
  bool recorded_ = false;         // this episode is in history_
  double episode_start_s_ = 0.0;  // executor clock
  std::chrono::steady_clock::time_point
      episode_wall_start_{};  // the wall's (faster than real time)

  // Touched by the control thread's tick observer, which must never take mutex_ (stop() joins
  // that thread while holding it).
  std::atomic<std::int64_t> ticks_{0};
  std::atomic<bool> episode_over_{false};  // the robot reported done; the frame thread logs it

  mutable std::mutex listeners_mutex_;
  std::vector<TickObserver> listeners_;

  mutable std::mutex history_mutex_;
  std::deque<EpisodeRecord> history_;
  std::size_t history_total_ = 0;

  mutable std::mutex frame_mutex_;
  std::condition_variable frame_wake_;
  std::map<std::string, Image> frames_;  // the newest observation's images, by camera
  std::uint64_t frame_id_ = 0;
  bool frames_stop_ = false;
  std::thread frame_thread_;
};

// A Session over the nav simulator (SimRobot built from config.robot).
std::unique_ptr<Session> make_sim_session(const RuntimeConfig& config,
                                          std::shared_ptr<ActionSource> source);

}  // namespace vla::runtime
