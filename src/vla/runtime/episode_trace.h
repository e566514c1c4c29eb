// EpisodeTrace: what one episode did, tick by tick, for the console's live plots, its timeline
// and the replay after the episode (GET /v1/trace*, docs/serve.md): the control ticks (time,
// robot position / velocity / state, the applied action, stopped and why), the chunks the
// policy predicted (start time, rows, inference latency), events (instruction changes, JSON
// commands, safety interventions, the episode's end) and downsampled JPEG frames of the policy's
// camera.
//
// Fed by Session: record_tick() from the control thread's tick observer (one short lock of the
// trace's own mutex and a copy of the tick — never Session::mutex_), record_chunk() from the
// inference thread (TracingSource), offer_frame() / note_safety() from the session's frame
// thread, note() from the session's methods. Readers copy under the same mutex. Thread-safe.
//
// Memory is bounded whatever the episode's length. Caps: kMaxTicks ticks, kMaxChunks chunks,
// kMaxFrames frames, kMaxEvents events. When ticks, chunks or frames reach their cap, every
// second one kept is dropped and from then on only every second one offered is kept (the stride
// doubles): a long episode stays covered end to end, at a coarser step. What that costs at most:
// ticks ~300 B each for nav (5 state values), ~4.5 MB; frames one JPEG each, ~10 KB at the
// robot's default 128×128, ~3 MB; chunks rows × dims × 8 B plus ~40 B a row, from ~0.2 MB (4 × 2
// rows) to ~6 MB (50 × 7): under 20 MB in all. Events beyond their cap are counted, not kept.
// Ticks after the one that ended the episode are not recorded (the executor keeps braking at
// 50 Hz until the next episode).
// Cost on the control thread: record_tick ~0.22 µs (the tick's vectors copied before the lock,
// a pointer appended under it); a reader holds the lock only to copy pointers (~12 µs for a
// whole 15,000-tick trace), never while it builds JSON.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/core/image.h"
#include "vla/runtime/executor.h"
#include "vla/runtime/safety.h"
#include "vla/sim/env.h"

namespace vla::runtime {

struct TraceTick {
  std::int64_t index = 0;  // control ticks of this episode before this one
  double time_s = 0.0;     // episode time (executor clock - the episode's start)
  std::vector<double> position, velocity, state;  // RobotStatus, before the action
  std::vector<double> action;                     // applied; empty when stopped
  bool stopped = false;
  std::string reason;  // why it stopped
};

struct TraceChunk {
  std::int64_t index = 0;  // chunks predicted this episode before this one
  std::uint64_t sequence = 0;
  double start_s = 0.0;  // episode time of the observation it was predicted from
  double dt_s = 0.0;
  double latency_s = 0.0;  // ActionSource::infer wall time
  std::vector<std::vector<double>> rows;
  // Where the robot would be after each row, from its state when the chunk arrived
  // (Robot::predicted_path: world-frame [x, y, z] m); empty where the robot cannot say.
  std::vector<std::array<double, 3>> path;
};

struct TraceEvent {
  double time_s = 0.0;     // episode time
  std::int64_t tick = 0;   // ticks of the episode before it
  std::string kind;        // "instruction", "command", "end", or a safety kind ("estop", ...)
  std::string text;        // the instruction, the command, the intervention's reason
  std::int64_t count = 1;  // safety: interventions of this kind merged into it
  double last_s = 0.0;     // episode time of the last one merged
};

struct TraceFrame {
  std::uint64_t id = 0;   // the session's frame id
  std::int64_t tick = 0;  // ticks of the episode before it was rendered
  double time_s = 0.0;
  std::shared_ptr<const std::string> jpeg;
};

// The unit of a world's action value: by its interface (joint targets and their deltas "rad")
// and else by its name ("v" → "m/s", "omega" → "rad/s", "dx" → "m", "drz" → "rad"); the
// gripper command "0–1, 1 = open"; "" when unknown. And a label for plots ("omega" → "ω").
std::string action_unit(const std::string& name, sim::ActionInterface interface);
std::string action_label(const std::string& name);

class EpisodeTrace {
 public:
  static constexpr std::size_t kMaxTicks = 15000;  // 5 min at 50 Hz before thinning
  static constexpr std::size_t kMaxChunks = 2000;
  static constexpr std::size_t kMaxFrames = 300;
  static constexpr std::size_t kMaxEvents = 500;
  static constexpr double kFrameIntervalS = 0.25;  // frames kept at most this often (4 Hz)
  static constexpr int kJpegQuality = 75;
  // Non-latching interventions of one kind less than this apart are one event (with a count).
  static constexpr double kMergeS = 1.0;

  // The world's action and state names (plots label the values with them).
  void set_layout(std::vector<std::string> action_names, sim::ActionInterface interface,
                  std::vector<std::string> state_names);
  // Forgets everything: episode `episode` starts at `origin_s` on the executor's clock.
  void begin(std::int64_t episode, double origin_s);

  void record_tick(const TickRecord& tick);
  void record_chunk(const ActionReply& reply, double observed_s,
                    std::vector<std::array<double, 3>> path = {});
  void note(const std::string& kind, const std::string& text, double time_s);
  // Interventions of this episode not seen before (by kind and first time) become events; a
  // non-latching one within kMergeS of the last event of its kind is counted into that one.
  void note_safety(const SafetySnapshot& snapshot);
  // Whether offer_frame would keep a frame at executor time `now_s` (the caller then copies the
  // image): ticks advanced since the last frame kept, and kFrameIntervalS (× stride) passed.
  bool wants_frame(double now_s) const;
  void offer_frame(std::uint64_t id, const Image& image, double now_s);

  // {"episode", "ticks_total", "tick_stride", "next", "action_names", "action_units",
  //  "action_labels", "state_names", "ticks": [ticks with index >= since, at most max_ticks],
  //  "chunks": [chunks with index >= chunks_since], "events", "frames": [{"id","tick","time_s"}],
  //  "dropped_events"}
  nlohmann::json to_json(std::int64_t since = 0, std::int64_t chunks_since = 0,
                         std::size_t max_ticks = kMaxTicks) const;
  // The newest frame rendered before tick `tick` (the first one when none was), or nullptr.
  std::shared_ptr<const TraceFrame> frame_at(std::int64_t tick) const;
  std::int64_t episode() const;
  std::int64_t ticks_total() const;

 private:
  // Whether one more event fits (counting it as dropped when not); caller holds mutex_.
  bool event_room_locked();
  void insert_in_time_order_locked(TraceEvent e);  // by time_s, after equal times

  mutable std::mutex mutex_;
  std::int64_t episode_ = 0;
  double origin_s_ = 0.0;
  std::vector<std::string> action_names_, action_units_, state_names_;
  std::int64_t ticks_total_ = 0, chunks_total_ = 0;
  std::int64_t tick_stride_ = 1, chunk_stride_ = 1, frame_stride_ = 1;
  bool ended_ = false;
  std::string last_command_;
  // Shared, immutable once recorded: a reader copies pointers under the lock, not the values.
  std::vector<std::shared_ptr<const TraceTick>> ticks_;
  std::vector<std::shared_ptr<const TraceChunk>> chunks_;
  std::vector<TraceEvent> events_;
  std::int64_t dropped_events_ = 0;
  std::vector<std::shared_ptr<const TraceFrame>> frames_;
  std::int64_t last_frame_tick_ = -1;
  double last_frame_s_ = -1e300;
  // Interventions seen: all before seen_until_s_, and these kinds at exactly that time.
  double seen_until_s_ = -1e300;
  std::vector<int> kinds_at_seen_;
  void add_safety_event_locked(const Intervention& i);
};

}  // namespace vla::runtime
