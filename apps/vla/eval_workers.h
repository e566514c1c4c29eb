// Closed-loop evaluation across processes. `vla eval --workers N` launches N ranks of this very
// command (launch_ranks.h, as `vla train --nproc` does); a rank — under that launcher, under
// torchrun, or from a hand-written script setting RANK and WORLD_SIZE — runs the episodes of its
// shard (plan index % WORLD_SIZE == RANK) and writes them to OUT/shards/; the launcher, or rank
// 0 when there is no launcher, merges them into the one report the serial run writes.
#pragma once

#include <filesystem>
#include <string>

#include "vla/eval/closed_loop.h"

namespace vla::app {

// This process's shard, from RANK / WORLD_SIZE ({0, 1} when they are unset).
eval::EpisodeShard shard_from_environment();

// Runs `vla eval` as `workers` local ranks with the arguments this process was started with,
// less `--workers N` and with `--threads` per rank, and waits for them (their shards land in
// `shard_dir`). Throws vla::Error naming a rank that failed.
void launch_eval_workers(int workers, int threads_per_worker);

// Where the shards of a run writing its report to `out` go.
std::filesystem::path shard_dir(const std::string& out);

// Waits until every shard of `count` is in `dir` (rank 0 of an outside launcher, whose ranks
// finish when they finish; a shard file appears whole), at most `timeout_s`; throws vla::Error
// naming the shards still missing.
void wait_for_shards(const std::filesystem::path& dir, int count, double timeout_s);

}  // namespace vla::app
