// Episode datasets in HDF5, laid out like robomimic so any HDF5 tool can read them
// (docs/datasets.md has the full layout):
//
//   DIR/episodes.hdf5                 index: /data (attrs total, num_demos, env, env_args)
//                                     /data/demo_<i> → external link into the episode file
//   DIR/episodes/demo_<i>.hdf5        /data/demo_<i>/obs/<camera>  uint8  [T, H, W, 3]
//                                     /data/demo_<i>/obs/front_depth uint16 [T, H, W] (mm)
//                                     /data/demo_<i>/obs/state     float64 [T, D_s]
//                                     /data/demo_<i>/actions       float64 [T, D_a]
//                                     /data/demo_<i>/actions_text  string [T] (JSON commands)
//                                     /data/demo_<i>/rewards, dones
//                                     /data/demo_<i>/timestamps    float64 [T] (optional, s)
//                                     /data/demo_<i>/actions_<space> float64 [T, D] (optional)
//                                     /data/demo_<i>/audio         float32 [N] (optional track)
//                                     attrs: instruction, seed, success, target, num_samples,
//                                     metadata (optional JSON text, e.g. runtime interventions)
//
// Crash safety: each episode file is written under a temporary name, fsynced and renamed, and
// the index is rebuilt the same way after each episode. A SIGKILL at any moment leaves every
// completed episode readable and the index openable; reopening removes temporaries and resumes
// at the next index, so nothing is duplicated.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/core/image.h"
#include "vla/core/observation.h"

namespace vla::data {

inline constexpr const char* kEpisodeIndexName = "episodes.hdf5";
inline constexpr const char* kEpisodeDirName = "episodes";

struct Episode {
  std::string instruction;
  std::uint64_t seed = 0;
  bool success = false;
  std::string target;
  std::string action_interface;                      // "json" or "twist"
  std::vector<Image> front;                          // [T] RGB frames (may be empty: no camera)
  std::vector<std::vector<std::uint16_t>> depth_mm;  // [T] H*W each (may be empty)
  std::vector<std::vector<double>> states;           // [T][D_s]
  std::vector<std::vector<double>> actions;          // [T][D_a]
  std::vector<std::string> action_texts;             // [T] or empty
  std::vector<double> rewards;                       // [T]
  std::vector<std::uint8_t> dones;                   // [T]
  std::vector<double> timestamps;                    // [T] seconds, or empty (deployed runs)
  std::string metadata;                              // JSON text, or empty (deployed runs)
  // Arm worlds (all optional, empty for nav):
  std::map<std::string, std::vector<Image>> cameras;  // obs/<name> [T] RGB, e.g. "overhead"
  // More action spaces for the same steps: <name> [T][D], e.g. "actions_ee_delta".
  std::map<std::string, std::vector<std::vector<double>>> extra_actions;
  std::vector<float> audio;  // the episode's whole sound track, mono (dataset "audio")
  int audio_sample_rate_hz = 16000;
  std::string annotations;  // JSON text (attr "annotations"): caption, QA, rewrites, context

  std::size_t num_samples() const { return actions.size(); }
  // Throws vla::Error (invalid argument) when the per-step arrays disagree in length or shape.
  void validate() const;
};

// What the microphone held at step t: the audio_window_s seconds of ep.audio before
// ep.timestamps[t] (samples [round(time·rate) − n, round(time·rate)), zeros before the track
// begins), as sim microphones fill Observation::audio. Empty when the episode has no audio
// track; throws vla::Error (invalid argument) when it has audio but no timestamps.
AudioClip audio_window(const Episode& ep, std::size_t t, double window_s);

class EpisodeWriter {
 public:
  // Opens or creates DIR; counts completed episodes and deletes leftover temporaries.
  // `env_args` (JSON) is stored on /data as robomimic does.
  EpisodeWriter(std::filesystem::path dir, nlohmann::json env_args);

  int num_episodes() const { return count_; }  // the next episode gets this index
  void append(const Episode& episode);

 private:
  void write_index() const;
  std::filesystem::path dir_;
  nlohmann::json env_args_;
  int count_ = 0;
  std::uint64_t total_samples_ = 0;
};

class EpisodeReader {
 public:
  // `path` is DIR or DIR/episodes.hdf5. Throws vla::Error (bad file / I/O) naming the file.
  explicit EpisodeReader(const std::filesystem::path& path);
  int size() const { return count_; }
  nlohmann::json env_args() const { return env_args_; }
  Episode read(int index) const;

 private:
  std::filesystem::path index_path_;
  int count_ = 0;
  nlohmann::json env_args_;
};

}  // namespace vla::data
