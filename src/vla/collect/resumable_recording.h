// The resumable recording loop shared by every world's expert recorder: episode i of a dataset
// always uses seed mix_seed(seed, i) and task names[i % n], so a re-run over an existing
// directory starts at the first index not yet on disk and produces the episodes an
// uninterrupted run would have (the crash safety itself is EpisodeWriter's). A re-run with other
// settings (env_args) is refused before anything is written: the folder would mix two datasets.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/data/episode_dataset.h"

namespace vla::collect {

struct EpisodeSlot {
  int index = 0;           // position in the dataset
  std::uint64_t seed = 0;  // mix_seed(recording seed, index)
  std::string task;        // names[index % names.size()]
};

struct ResumableRecording {
  int episodes = 0;                // total wanted in DIR (existing ones count)
  std::uint64_t seed = 0;          // the recording's seed
  std::vector<std::string> names;  // task names, taken round-robin; must not be empty
  // Runs one episode. Called only for indices not yet on disk, in order, so a world's
  // environment can be built lazily on the first call (a complete dataset builds nothing).
  std::function<data::Episode(const EpisodeSlot&)> run;
  std::function<void(int index, const data::Episode&)> on_episode;  // optional
  // env_args keys that older recordings did not store, with the value they were recorded with.
  nlohmann::json absent_settings = nlohmann::json::object();
};

// Opens (or creates) DIR with `env_args`, appends the missing episodes and returns the number
// of episodes in DIR afterwards. Throws vla::Error: invalid argument when `names` is empty, bad
// config naming every setting that differs when DIR was recorded with other env_args, I/O
// naming the file and the reason when a write fails (DIR then holds the episodes completed so
// far, and the same call resumes from there).
int record_resumable(const std::filesystem::path& dir, const nlohmann::json& env_args,
                     const ResumableRecording& recording);

}  // namespace vla::collect
