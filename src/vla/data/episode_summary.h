// What a dataset browser lists about each episode of an episode dataset (episode_dataset.h),
// read from attributes and dataset shapes only: no frame, state or sound is read, so listing a
// dataset of long camera episodes costs a few HDF5 metadata reads per episode.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace vla::data {

struct EpisodeSummary {
  int index = 0;
  std::string instruction;
  std::string target;
  std::string action_interface;
  std::uint64_t seed = 0;
  bool success = false;
  std::size_t length = 0;            // T, the number of steps (rows of "actions")
  std::vector<std::string> cameras;  // obs/<name> [T, H, W, 3], "front" first when present
  bool has_depth = false;            // obs/front_depth
  std::size_t audio_samples = 0;     // length of the "audio" track (0: no sound)
  bool has_annotations = false;
  bool has_metadata = false;
  // Set when this episode cannot be read (its file missing or damaged); the message names the
  // file. The other fields are then defaults, and the rest of the list is still read.
  std::string error;
};

// Turns off HDF5's own error-stack printing on the calling thread. Our errors name the file and
// what failed; HDF5's dump on stderr would bury that line. A thread-safe HDF5 build keeps this
// setting per thread, so every episode read and write (EpisodeReader, EpisodeWriter,
// read_episode_summaries) calls it on its own thread; callers need it only around HDF5 calls of
// their own.
void quiet_hdf5_errors_on_this_thread();

// One summary per episode in DIR/episodes.hdf5, in index order. Throws vla::Error (naming the
// file) only when the index itself cannot be read.
std::vector<EpisodeSummary> read_episode_summaries(const std::filesystem::path& dir);

}  // namespace vla::data
