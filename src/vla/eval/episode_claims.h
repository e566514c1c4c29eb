// Episodes handed out one at a time to the processes of a closed-loop run on one machine
// (`vla eval --workers N`): a small file holding two counters, changed under an exclusive
// flock, so a worker that is done asks for the next plan index instead of owning a fixed
// round-robin share. Episodes differ in length (a success ends early, a timeout runs the whole
// budget), so a fixed share leaves one worker idle while the other still has a queue.
//
// Each plan index is handed out exactly once across every process sharing the file (the
// counter only grows), so the shards still cover the plan once and merge into the serial run.
// Needs a file system whose flock works across the processes (a local one); ranks on other
// hosts (an outside launcher) keep the round-robin shards.
#pragma once

#include <cstdint>
#include <filesystem>

namespace vla::eval {

class EpisodeClaims {
 public:
  // Creates (or truncates) the file with both counters at zero. Throws vla::Error (I/O).
  static void create(const std::filesystem::path& path);
  // Opens a file made by create(). Throws vla::Error (I/O) naming it.
  explicit EpisodeClaims(const std::filesystem::path& path);
  ~EpisodeClaims();
  EpisodeClaims(const EpisodeClaims&) = delete;
  EpisodeClaims& operator=(const EpisodeClaims&) = delete;

  // The next unclaimed plan index (0, 1, 2, ... across all processes; may exceed the plan).
  std::int64_t next();
  // Counts one finished episode; returns the number finished by all processes so far.
  std::int64_t finished();

  // A claim predicate for ClosedLoopConfig::claim: called with the plan indices in increasing
  // order, true for exactly the indices this process claimed. Works because a process asks for
  // a new index only once it has reached its last one, so the index it gets is never behind it.
  bool claims(int plan_index);

 private:
  std::int64_t add(int slot, std::int64_t delta);
  std::filesystem::path path_;
  int fd_ = -1;
  std::int64_t mine_ = -1;  // the last index this process claimed
};

}  // namespace vla::eval
