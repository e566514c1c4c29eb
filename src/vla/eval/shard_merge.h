// Closed-loop evaluation in several processes (`vla eval --workers N`): each worker runs one
// shard of the plan (ClosedLoopConfig::shard) and writes it as JSON (plus its GIF frames as
// PNGs); merge_shards puts the episodes back in plan order and recomputes the report's rows, so
// the merged result equals the serial run for the same seeds (episodes are independent: each
// one's layout, instruction and policy sampling derive from its own seed).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "vla/eval/closed_loop.h"

namespace vla::eval {

// The shard's episodes with their plan indices, its interface and frame indices; full double
// precision (nlohmann prints doubles so they read back exactly).
nlohmann::json shard_json(const ClosedLoopResult& shard);
// Inverse of shard_json (gif frames are not in it); throws vla::Error (bad config) naming a
// missing or mistyped field.
ClosedLoopResult shard_from_json(const nlohmann::json& j);

// Writes DIR/shard_<k>.json and DIR/shard_<k>_gif_<i>.png; read_shard reads them back.
void write_shard(const std::filesystem::path& dir, int k, const ClosedLoopResult& shard);
ClosedLoopResult read_shard(const std::filesystem::path& dir, int k);

// The serial result from the shards of `config` (as run_closed_loop resolves it): episodes and
// GIF frames in plan order, the groups recomputed. Throws vla::Error (internal) when the shards
// do not cover the plan exactly once or disagree on the interface.
ClosedLoopResult merge_shards(const ClosedLoopConfig& config, std::vector<ClosedLoopResult> shards);

}  // namespace vla::eval
