// EpisodeLog: records what a deployed run did, in the project's episode format
// (data/episode_dataset.h), so runs can be replayed and fine-tuned on.
//
// One sample per logged control tick: the camera frame current at that tick (the latest one
// rendered; episodes need a frame per sample, so missing ones repeat the nearest earlier frame),
// the robot state, the action sent (zeros when the safety layer stopped the robot; JSON policies
// log the command text and its (distance, angle) signature), reward (1 on success) and done.
// Timestamps (executor clock, seconds) go to the episode's `timestamps` dataset; the robot
// clock, interventions and instruction changes to its `metadata` JSON attribute.
// Thread-safe: the control thread records while the session begins and ends episodes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/core/image.h"
#include "vla/runtime/safety.h"

namespace vla::data {
class EpisodeWriter;
}

namespace vla::runtime {

struct LoggedStep {
  double time_s = 0.0;        // executor clock
  double robot_time_s = 0.0;  // robot clock
  std::vector<double> state;
  std::vector<double> action;  // what reached the robot (zeros while stopped)
  std::string action_text;     // JSON-command policies
  Image frame;                 // may be empty: the previous frame is repeated
  double reward = 0.0;
  bool done = false;
};

class EpisodeLog {
 public:
  // Opens or creates the episode dataset DIR (EpisodeWriter).
  EpisodeLog(std::filesystem::path dir, nlohmann::json env_args);
  ~EpisodeLog();

  // Starts a fresh episode; an unfinished one is dropped.
  void begin(std::uint64_t seed, const std::string& target, const std::string& action_interface,
             int action_dim);
  void set_instruction(const std::string& instruction, double time_s);
  void record(LoggedStep step);
  void record_intervention(const Intervention& intervention);
  // Writes the episode when it has samples; returns its index in the dataset, or -1.
  int end(bool success);
  // Drops the episode being recorded without writing anything (what is on disk stays).
  void discard();

  bool active() const;
  int samples() const;
  int episodes_written() const;
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::unique_ptr<data::EpisodeWriter> writer_;
  mutable std::mutex mutex_;
  bool active_ = false;
  std::uint64_t seed_ = 0;
  std::string target_, interface_, instruction_;
  int action_dim_ = 0;
  std::vector<LoggedStep> steps_;
  nlohmann::json interventions_ = nlohmann::json::array();
  nlohmann::json instructions_ = nlohmann::json::array();
};

}  // namespace vla::runtime
