#include "vla/runtime/episode_log.h"

#include <algorithm>

#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/data/episode_dataset.h"

namespace vla::runtime {

EpisodeLog::EpisodeLog(std::filesystem::path dir, nlohmann::json env_args)
    : dir_(std::move(dir)),
      writer_(std::make_unique<data::EpisodeWriter>(dir_, std::move(env_args))) {}

EpisodeLog::~EpisodeLog() = default;

void EpisodeLog::begin(std::uint64_t seed, const std::string& target,
                       const std::string& action_interface, int action_dim) {
  std::lock_guard lock(mutex_);
  if (active_ && !steps_.empty()) {
    log::warn("episode log: dropping an unfinished episode of {} samples", steps_.size());
  }
  active_ = true;
  seed_ = seed;
  target_ = target;
  interface_ = action_interface;
  action_dim_ = action_dim;
  instruction_.clear();
  steps_.clear();
  interventions_ = nlohmann::json::array();
  instructions_ = nlohmann::json::array();
}

void EpisodeLog::set_instruction(const std::string& instruction, double time_s) {
  std::lock_guard lock(mutex_);
  if (!active_ || instruction == instruction_) return;
  instruction_ = instruction;
  instructions_.push_back({{"time_s", time_s}, {"instruction", instruction}});
}

void EpisodeLog::record(LoggedStep step) {
  std::lock_guard lock(mutex_);
  if (!active_) return;
  if (step.action.empty()) step.action.assign(static_cast<std::size_t>(action_dim_), 0.0);
  steps_.push_back(std::move(step));
}

void EpisodeLog::record_intervention(const Intervention& i) {
  std::lock_guard lock(mutex_);
  if (!active_) return;
  interventions_.push_back({{"time_s", i.time_s},
                            {"last_s", i.last_s},
                            {"kind", to_string(i.kind)},
                            {"reason", i.reason},
                            {"count", i.count}});
}

int EpisodeLog::end(bool success) {
  std::lock_guard lock(mutex_);
  if (!active_) return -1;
  active_ = false;
  if (steps_.empty()) return -1;
  data::Episode e;
  e.instruction = instruction_;
  e.seed = seed_;
  e.success = success;
  e.target = target_;
  e.action_interface = interface_;
  // Every sample needs a frame once any has one: repeat the nearest earlier (or the first).
  const Image* first = nullptr;
  for (const auto& s : steps_) {
    if (!s.frame.empty()) {
      first = &s.frame;
      break;
    }
  }
  const Image* last = first;
  bool any_text = false;
  for (const auto& s : steps_) any_text = any_text || !s.action_text.empty();
  nlohmann::json robot_time = nlohmann::json::array();
  for (auto& s : steps_) {
    if (first != nullptr) {
      const bool usable = !s.frame.empty() && s.frame.channels == 3 &&
                          s.frame.width == first->width && s.frame.height == first->height;
      if (usable) last = &s.frame;
      e.front.push_back(usable ? s.frame : *last);
    }
    e.states.push_back(s.state);
    e.actions.push_back(s.action);
    if (any_text) e.action_texts.push_back(s.action_text);
    e.rewards.push_back(s.reward);
    e.dones.push_back(s.done ? 1 : 0);
    e.timestamps.push_back(s.time_s);
    robot_time.push_back(s.robot_time_s);
  }
  if (!e.dones.empty()) e.dones.back() = 1;
  if (success && !e.rewards.empty()) e.rewards.back() = 1.0;
  e.metadata = nlohmann::json{{"source", "vla runtime"},
                              {"robot_time_s", robot_time},
                              {"interventions", interventions_},
                              {"instructions", instructions_}}
                   .dump();
  const int index = writer_->num_episodes();
  try {
    writer_->append(e);
  } catch (const std::exception& ex) {
    log::error("episode log: writing episode {} to {} failed: {}", index, dir_.string(), ex.what());
    steps_.clear();
    return -1;
  }
  log::info("episode log: wrote episode {} ({} samples, success {}) to {}", index, steps_.size(),
            success, dir_.string());
  steps_.clear();
  return index;
}

void EpisodeLog::discard() {
  std::lock_guard lock(mutex_);
  active_ = false;
  steps_.clear();
}

bool EpisodeLog::active() const {
  std::lock_guard lock(mutex_);
  return active_;
}

int EpisodeLog::samples() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(steps_.size());
}

int EpisodeLog::episodes_written() const {
  std::lock_guard lock(mutex_);
  return writer_->num_episodes();
}

}  // namespace vla::runtime
