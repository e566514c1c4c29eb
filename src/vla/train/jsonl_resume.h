// A resumed run's metrics.jsonl: keep the lines of the steps it is resuming from, drop the
// ones written after its checkpoint (they will be written again), so the log never holds a step
// twice. Shared by the Trainer's log (metrics_log.h) and PPO's (rl/ppo_metrics.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace vla::train {

// Reads `path` (absent: nothing), calls `keep` on each parsed line whose `key` is at most
// `keep_through` (in file order), and rewrites the file with just those lines. A torn last
// line (a crash mid-write) is dropped; any other line that does not parse, or that `keep`
// rejects by throwing nlohmann::json::exception, is vla::Error (bad file) naming the file and
// the line.
void rewrite_kept_jsonl(const std::filesystem::path& path, const std::string& key,
                        std::int64_t keep_through,
                        const std::function<void(const nlohmann::json&)>& keep);

}  // namespace vla::train
