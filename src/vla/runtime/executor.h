// Executor: the dual-rate loop that drives a Robot from an ActionSource (seed 004: policy at
// ~10 Hz, controller at 50 Hz; seed 003: asynchronous inference).
//
//   inference thread — observes the robot, asks the source for the next chunk while the current
//                      one executes: a new request starts when the queued actions cover less
//                      than request_below_s, or the newest chunk is older than
//                      refresh_interval_s (so fresh chunks keep arriving well within the safety
//                      layer's stale timeout). Exceptions are caught, logged and counted; the
//                      missing chunks then trip the stale timeout and the robot stops.
//   control thread   — at control_hz (default 50) takes the scheduler's blended action for
//                      now, passes it through the SafetyLayer and applies it (or stops the
//                      robot). JSON-command sources go through Robot::execute_command instead,
//                      one command per inference, paced in real time, aborted when the safety
//                      layer latches.
// The episode ends when the robot reports episode_done; the control thread then only brakes.
// start()/stop() are idempotent and join both threads (no leaks); the destructor stops.
// Thread-safe: status(), set_instruction(), safety().estop() from any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "vla/runtime/action_source.h"
#include "vla/runtime/chunk_scheduler.h"
#include "vla/runtime/loop_stats.h"
#include "vla/runtime/robot.h"
#include "vla/runtime/safety.h"

namespace vla::runtime {

struct ExecutorConfig {
  double control_hz = 50.0;
  double request_below_s = 0.6;     // request the next chunk when less than this is queued ...
  double refresh_interval_s = 0.2;  // ... or when the newest chunk is older than this
  double error_backoff_s = 0.1;     // wait after a failed inference
  std::uint64_t seed = 0;           // request k samples with mix_seed(seed, k)
  // Think before acting (ActionRequest::think): the source's answer is cached and sent back
  // with every request, reasoning re-run once every think_every_steps control ticks (the
  // dual-frequency inference of InstructVLA), and at a new instruction or episode.
  bool think = false;
  std::int64_t think_every_steps = 50;
  // Latent-action caching (ActionRequest::cache_latent), the other half of dual-frequency
  // inference: the prefix the source encoded is reused for requests within this many control
  // ticks of when it was encoded (same episode, instruction and thought), so between those
  // only the action expert runs. 0 = encode at every request.
  std::int64_t latent_every_steps = 0;

  template <class V>
  void visit(V& v) {
    v("control_hz", control_hz);
    v("request_below_s", request_below_s);
    v("refresh_interval_s", refresh_interval_s);
    v("error_backoff_s", error_backoff_s);
    v("seed", seed);
    v("think", think);
    v("think_every_steps", think_every_steps);
    v("latent_every_steps", latent_every_steps);
  }
  void validate() const;  // throws kBadConfig naming the field
};

// What the control thread did in one tick (episode logging, tests).
struct TickRecord {
  double time_s = 0.0;         // executor clock
  RobotStatus robot;           // before the action
  std::vector<double> action;  // applied; empty when the robot was stopped
  std::string command;         // JSON path: the command executing
  bool stopped = false;
  std::string stop_reason;
};
using TickObserver = std::function<void(const TickRecord&)>;

struct ExecutorStatus {
  bool running = false;
  bool json_commands = false;
  bool episode_done = false;
  bool inference_paused = false;
  std::int64_t control_ticks = 0;
  std::int64_t inference_calls = 0, inference_errors = 0;
  std::int64_t latent_reuses = 0;  // replies that acted on a cached prefix (latent_every_steps)
  std::string last_error;          // of the last failed inference
  std::uint64_t current_sequence = 0;
  std::int64_t chunks_accepted = 0, replies_discarded = 0, chunks_rejected = 0;
  std::vector<std::vector<double>> current_chunk;  // newest chunk's rows
  double current_chunk_start_s = 0.0;
  std::string current_command;  // JSON path
  std::string thought;          // think: the answer the newest reply's actions read
  std::vector<double> last_action;
  bool stopped = true;
  std::string stop_reason;
  LoopStatsSnapshot control;        // period jitter, overruns; latency = observation → action
  Percentiles inference_latency_s;  // ActionSource::infer wall time
  bool faster_than_real_time = false;
  // Executor seconds per wall second since the episode began (1 in real time; more while the
  // clock runs ahead: set_faster_than_real_time).
  double speedup = 1.0;
};

class Executor {
 public:
  Executor(std::shared_ptr<Robot> robot, std::shared_ptr<ActionSource> source,
           ExecutorConfig config = ExecutorConfig{}, SafetyConfig safety = SafetyConfig{},
           SchedulerConfig scheduler = SchedulerConfig{});
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  void start();
  void stop();  // joins the threads; the robot gets one brake period
  bool running() const { return running_.load(); }

  // Validated (validate_instruction); takes effect with the next inference request.
  void set_instruction(const std::string& instruction);
  std::string instruction() const;
  // The inference thread stops asking while paused (tests, operators): the robot then stops
  // after the stale timeout.
  void set_inference_paused(bool paused);
  // Faster than real time, for simulated robots (Robot::simulated()): whenever no inference is
  // wanted or in flight the executor's clock jumps to the next tick instead of waiting for it,
  // so an episode runs as fast as the robot steps and inference allow. While a request is in
  // flight the clock runs at the wall's pace, so the robot executes the previous chunk for the
  // inference latency exactly as it would in real time (what the policy sees is unchanged).
  // Throws vla::Error (invalid argument) for a robot that is not simulated.
  void set_faster_than_real_time(bool on);
  bool faster_than_real_time() const { return fast_.load(); }
  // Called on the control thread after every tick; set before start().
  void set_tick_observer(TickObserver observer);
  // New episode (call while stopped, after Robot::reset): drops queued chunks and stats.
  void new_episode();

  SafetyLayer& safety() { return safety_; }
  const SafetyLayer& safety() const { return safety_; }
  ExecutorStatus status() const;
  // The executor's monotonic clock, seconds: the wall clock since construction plus the time
  // skipped faster than real time.
  double now_s() const;
  const ExecutorConfig& config() const { return config_; }

 private:
  struct Pending {
    ActionReply reply;
    double observed_s = 0.0;
  };
  struct Thought {  // the inference thread's cache of the source's answer (config_.think)
    std::string text, instruction;
    std::uint64_t episode = 0;
    double at_s = -1e300;
  };
  struct Latent {  // ... and of its encoded prefix (config_.latent_every_steps)
    std::shared_ptr<const LatentHandle> handle;
    std::string instruction, thought;
    std::uint64_t episode = 0;
    double at_s = -1e300;
  };
  void inference_loop();
  void control_loop();
  void continuous_tick(double now);
  void json_tick(double now, double& next_tick);
  std::optional<Pending> take_reply();
  bool want_request(double now) const;  // caller holds mutex_
  // Sleeps until executor time t_s; false when stop() interrupted it.
  bool sleep_until(double t_s);
  void finish_tick(const TickRecord& record);

  std::shared_ptr<Robot> robot_;
  std::shared_ptr<ActionSource> source_;
  ExecutorConfig config_;
  ActionSourceInfo info_;
  SafetyLayer safety_;
  ChunkScheduler scheduler_;  // control thread (and status() under mutex_)
  LoopStats control_stats_;
  LoopStats inference_stats_;
  TickObserver observer_;
  std::chrono::steady_clock::time_point epoch_;
  std::atomic<bool> fast_{false};
  std::atomic<double> skipped_s_{0.0};                     // clock time skipped ahead of the wall
  double episode_wall0_s_ = 0.0, episode_clock0_s_ = 0.0;  // at new_episode (speedup)

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> running_{false};
  bool stop_requested_ = false;
  bool paused_ = false;
  bool request_in_flight_ = false;
  bool json_command_running_ = false;
  std::string instruction_;
  std::uint64_t episode_ = 0;  // new_episode() count: a new episode reasons afresh
  std::optional<Pending> inbox_;
  std::uint64_t next_sequence_ = 0;
  double newest_observed_s_ = -1e300;  // observation time of the newest accepted chunk
  double queued_until_s_ = -1e300;     // end time of the newest accepted chunk
  std::uint64_t last_command_sequence_ = 0;
  ExecutorStatus status_;
  std::thread inference_thread_, control_thread_;
};

}  // namespace vla::runtime
