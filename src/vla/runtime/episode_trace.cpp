#include "vla/runtime/episode_trace.h"

#include <algorithm>
#include <map>

namespace vla::runtime {
namespace {

// Keeps every second element (the first, third, ...): the thinning step of a full buffer.
template <class T>
void drop_every_second(std::vector<T>& items) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < items.size(); i += 2) items[out++] = std::move(items[i]);
  items.resize(out);
}

// Appends `item` when its index falls on the stride; thins the buffer first when it is full.
template <class T>
void offer_thinned(std::vector<T>& items, T&& item, std::int64_t index, std::int64_t& stride,
                   std::size_t cap) {
  if (index % stride != 0) return;
  if (items.size() >= cap) {
    drop_every_second(items);
    stride *= 2;
    if (index % stride != 0) return;
  }
  items.push_back(std::move(item));
}

nlohmann::json tick_json(const TraceTick& t) {
  return {{"i", t.index},           {"t", t.time_s},     {"position", t.position},
          {"velocity", t.velocity}, {"state", t.state},  {"action", t.action},
          {"stopped", t.stopped},   {"reason", t.reason}};
}

nlohmann::json chunk_json(const TraceChunk& c) {
  return {{"i", c.index},   {"sequence", c.sequence},   {"start_s", c.start_s},
          {"dt_s", c.dt_s}, {"latency_s", c.latency_s}, {"rows", c.rows},
          {"path", c.path}};
}

}  // namespace

std::string action_unit(const std::string& name, sim::ActionInterface interface) {
  // The gripper command s of every arm interface: 0 closed .. 1 fully open.
  if (name == "gripper") return "0–1, 1 = open";
  if (interface == sim::ActionInterface::kJointPosition ||
      interface == sim::ActionInterface::kJointDelta) {
    return "rad";  // joint targets (or target deltas) of revolute joints
  }
  static const std::map<std::string, std::string> units = {
      {"v", "m/s"},        {"omega", "rad/s"}, {"vx", "m/s"},       {"vy", "m/s"},  {"dx", "m"},
      {"dy", "m"},         {"dz", "m"},        {"drx", "rad"},      {"dry", "rad"}, {"drz", "rad"},
      {"distance_m", "m"}, {"angle_deg", "°"}, {"angle_rad", "rad"}};
  auto it = units.find(name);
  return it != units.end() ? it->second : std::string();
}

std::string action_label(const std::string& name) {
  if (name == "omega") return "ω";
  if (name == "drx") return "Δroll";
  if (name == "dry") return "Δpitch";
  if (name == "drz") return "Δyaw";
  if (name.size() == 2 && name[0] == 'd') return std::string("Δ") + name[1];
  return name;
}

void EpisodeTrace::set_layout(std::vector<std::string> action_names, sim::ActionInterface interface,
                              std::vector<std::string> state_names) {
  std::lock_guard lock(mutex_);
  action_units_.clear();
  for (const std::string& n : action_names) action_units_.push_back(action_unit(n, interface));
  action_names_ = std::move(action_names);
  state_names_ = std::move(state_names);
}

void EpisodeTrace::begin(std::int64_t episode, double origin_s) {
  std::lock_guard lock(mutex_);
  episode_ = episode;
  origin_s_ = origin_s;
  ticks_total_ = chunks_total_ = 0;
  tick_stride_ = chunk_stride_ = frame_stride_ = 1;
  ended_ = false;
  last_command_.clear();
  ticks_.clear();
  chunks_.clear();
  events_.clear();
  dropped_events_ = 0;
  frames_.clear();
  last_frame_tick_ = -1;
  last_frame_s_ = -1e300;
  seen_until_s_ = -1e300;
  kinds_at_seen_.clear();
}

void EpisodeTrace::record_tick(const TickRecord& tick) {
  // Copied before the lock: the control thread holds it only to append a pointer.
  auto t = std::make_shared<TraceTick>();
  t->position = tick.robot.position;
  t->velocity = tick.robot.velocity;
  t->state = tick.robot.state;
  t->action = tick.action;
  t->stopped = tick.stopped;
  t->reason = tick.stop_reason;
  std::lock_guard lock(mutex_);
  if (ended_) return;
  t->index = ticks_total_;
  t->time_s = tick.time_s - origin_s_;
  if (tick.robot.episode_done) {
    ticks_.push_back(std::move(t));  // the last tick is always kept, whatever the stride
  } else {
    offer_thinned(ticks_, std::shared_ptr<const TraceTick>(std::move(t)), ticks_total_,
                  tick_stride_, kMaxTicks);
  }
  if (!tick.command.empty() && tick.command != last_command_) {
    last_command_ = tick.command;
    if (event_room_locked()) {
      const double t = tick.time_s - origin_s_;
      events_.push_back({t, ticks_total_, "command", tick.command, 1, t});
    }
  }
  ++ticks_total_;
  if (tick.robot.episode_done) {
    ended_ = true;
    const std::string text = tick.robot.success ? "success" : "episode over";
    if (event_room_locked()) {
      const double t = tick.time_s - origin_s_;
      events_.push_back({t, ticks_total_ - 1, "end", text, 1, t});
    }
  }
}

void EpisodeTrace::record_chunk(const ActionReply& reply, double observed_s,
                                std::vector<std::array<double, 3>> path) {
  auto c = std::make_shared<TraceChunk>();
  c->path = std::move(path);
  c->sequence = reply.sequence;
  c->dt_s = reply.dt_s;
  c->latency_s = reply.latency_s;
  c->rows = reply.actions;
  std::lock_guard lock(mutex_);
  if (ended_) return;
  c->index = chunks_total_;
  c->start_s = observed_s - origin_s_;
  offer_thinned(chunks_, std::shared_ptr<const TraceChunk>(std::move(c)), chunks_total_,
                chunk_stride_, kMaxChunks);
  ++chunks_total_;
}

void EpisodeTrace::note(const std::string& kind, const std::string& text, double time_s) {
  std::lock_guard lock(mutex_);
  if (!event_room_locked()) return;
  // In time order, like the safety events (the caller's time may lag a tick).
  TraceEvent e{time_s - origin_s_, ticks_total_, kind, text};
  e.last_s = e.time_s;
  insert_in_time_order_locked(std::move(e));
}

bool EpisodeTrace::event_room_locked() {
  if (events_.size() < kMaxEvents) return true;
  ++dropped_events_;
  return false;
}

void EpisodeTrace::insert_in_time_order_locked(TraceEvent e) {
  auto at = std::upper_bound(events_.begin(), events_.end(), e.time_s,
                             [](double t, const TraceEvent& x) { return t < x.time_s; });
  events_.insert(at, std::move(e));
}

void EpisodeTrace::note_safety(const SafetySnapshot& snapshot) {
  // Pinned (latching) events are in `recent` too while it holds them; merged and in time order,
  // so the watermark below only ever moves forward.
  std::vector<Intervention> list(snapshot.pinned.begin(), snapshot.pinned.end());
  list.insert(list.end(), snapshot.recent.begin(), snapshot.recent.end());
  std::stable_sort(list.begin(), list.end(), [](const Intervention& a, const Intervention& b) {
    return a.time_s < b.time_s;
  });
  std::lock_guard lock(mutex_);
  for (const Intervention& i : list) {
    if (i.time_s < origin_s_ || i.time_s < seen_until_s_) continue;  // earlier or seen
    const int kind = static_cast<int>(i.kind);
    if (i.time_s == seen_until_s_) {
      if (std::find(kinds_at_seen_.begin(), kinds_at_seen_.end(), kind) != kinds_at_seen_.end()) {
        continue;
      }
      kinds_at_seen_.push_back(kind);
    } else {
      seen_until_s_ = i.time_s;
      kinds_at_seen_ = {kind};
    }
    add_safety_event_locked(i);
  }
}

void EpisodeTrace::add_safety_event_locked(const Intervention& i) {
  const double t = i.time_s - origin_s_;
  const std::string kind = to_string(i.kind);
  // Clamps alternate (velocity, acceleration, ...) and come back every few ticks while a policy
  // pushes the limits: one event per kind per burst, counted, keeps the timeline readable.
  if (!is_latching(i.kind)) {
    const auto recent = std::min<std::size_t>(events_.size(), 16);  // the kinds of one burst
    for (auto it = events_.rbegin(); it != events_.rbegin() + recent; ++it) {
      if (it->kind == kind && t - it->last_s <= kMergeS) {
        it->count += i.count;
        it->last_s = t;
        return;
      }
    }
  }
  if (!event_room_locked()) return;
  // The tick it happened at: the first recorded after its time (the snapshot lags a little).
  std::int64_t tick = ticks_total_;
  for (auto it = ticks_.rbegin(); it != ticks_.rend() && (*it)->time_s > t; ++it) {
    tick = (*it)->index;
  }
  TraceEvent e{t, tick, kind, i.reason};
  e.count = i.count;
  e.last_s = t;
  insert_in_time_order_locked(std::move(e));
}

bool EpisodeTrace::wants_frame(double now_s) const {
  std::lock_guard lock(mutex_);
  if (frames_.empty()) return true;
  return ticks_total_ > last_frame_tick_ &&
         now_s - last_frame_s_ >= kFrameIntervalS * static_cast<double>(frame_stride_);
}

void EpisodeTrace::offer_frame(std::uint64_t id, const Image& image, double now_s) {
  if (!wants_frame(now_s) || image.empty()) return;
  // Encoded outside the lock: the control thread's record_tick must not wait for a JPEG.
  auto jpeg = std::make_shared<const std::string>(encode_jpeg(image, kJpegQuality));
  std::lock_guard lock(mutex_);
  auto frame = std::make_shared<TraceFrame>();
  frame->id = id;
  frame->tick = ticks_total_;
  frame->time_s = now_s - origin_s_;
  frame->jpeg = std::move(jpeg);
  if (frames_.size() >= kMaxFrames) {
    drop_every_second(frames_);
    frame_stride_ *= 2;
  }
  frames_.push_back(std::move(frame));
  last_frame_tick_ = ticks_total_;
  last_frame_s_ = now_s;
}

nlohmann::json EpisodeTrace::to_json(std::int64_t since, std::int64_t chunks_since,
                                     std::size_t max_ticks) const {
  std::vector<std::shared_ptr<const TraceTick>> ticks;
  std::vector<std::shared_ptr<const TraceChunk>> chunks;
  std::vector<TraceEvent> events;
  std::vector<std::shared_ptr<const TraceFrame>> frames;
  nlohmann::json j;
  {
    // Pointers copied under the lock, turned into JSON outside it: the control thread waits on
    // this lock.
    std::lock_guard lock(mutex_);
    auto from = std::lower_bound(ticks_.begin(), ticks_.end(), since,
                                 [](const auto& t, std::int64_t i) { return t->index < i; });
    const auto to =
        from + static_cast<std::ptrdiff_t>(std::min<std::size_t>(max_ticks, ticks_.end() - from));
    ticks.assign(from, to);
    auto cfrom = std::lower_bound(chunks_.begin(), chunks_.end(), chunks_since,
                                  [](const auto& c, std::int64_t i) { return c->index < i; });
    chunks.assign(cfrom, chunks_.end());
    events = events_;
    frames = frames_;
    j["episode"] = episode_;
    j["ticks_total"] = ticks_total_;
    j["tick_stride"] = tick_stride_;
    j["chunks_total"] = chunks_total_;
    j["ended"] = ended_;
    j["action_names"] = action_names_;
    j["action_units"] = action_units_;
    j["state_names"] = state_names_;
    j["dropped_events"] = dropped_events_;
    // Where the next page starts: past the last tick sent, or all of them when none is left.
    j["next"] = to == ticks_.end() ? ticks_total_ : (*to)->index;
    j["chunks_next"] = chunks_total_;
  }
  nlohmann::json labels = nlohmann::json::array();
  for (const nlohmann::json& n : j["action_names"])
    labels.push_back(action_label(n.get<std::string>()));
  j["action_labels"] = std::move(labels);
  nlohmann::json& tj = j["ticks"] = nlohmann::json::array();
  for (const auto& t : ticks) tj.push_back(tick_json(*t));
  nlohmann::json& cj = j["chunks"] = nlohmann::json::array();
  for (const auto& c : chunks) cj.push_back(chunk_json(*c));
  nlohmann::json& ej = j["events"] = nlohmann::json::array();
  for (const TraceEvent& e : events) {
    ej.push_back({{"t", e.time_s},
                  {"tick", e.tick},
                  {"kind", e.kind},
                  {"text", e.text},
                  {"count", e.count},
                  {"last_t", e.last_s}});
  }
  nlohmann::json& fj = j["frames"] = nlohmann::json::array();
  for (const auto& f : frames) fj.push_back({{"id", f->id}, {"tick", f->tick}, {"t", f->time_s}});
  return j;
}

std::shared_ptr<const TraceFrame> EpisodeTrace::frame_at(std::int64_t tick) const {
  std::lock_guard lock(mutex_);
  if (frames_.empty()) return nullptr;
  auto it = std::upper_bound(
      frames_.begin(), frames_.end(), tick,
      [](std::int64_t t, const std::shared_ptr<const TraceFrame>& f) { return t < f->tick; });
  return it == frames_.begin() ? frames_.front() : *std::prev(it);
}

std::int64_t EpisodeTrace::episode() const {
  std::lock_guard lock(mutex_);
  return episode_;
}

std::int64_t EpisodeTrace::ticks_total() const {
  std::lock_guard lock(mutex_);
  return ticks_total_;
}

}  // namespace vla::runtime
