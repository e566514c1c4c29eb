// The evaluation report: results.json (machine-readable, for benchmarks that track results),
// report.md and report.html (tables, plots, a GIF of the first episodes), and the PNG plots.
//
// Files written into `out_dir` (created if needed; each atomically):
//   results.json                 always; format "libvla-eval", format_version 1
//   report.md, report.html       always
//   offline_distance_error.png, offline_rotation_error.png, offline_riemannian.png  (offline)
//   closed_loop_steps.png, episodes.gif                                              (closed loop)
// The GIF is skipped when no frames were recorded (e.g. gif_episodes = 0).
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vla/eval/closed_loop.h"
#include "vla/eval/offline_eval.h"
#include "vla/eval/qa_eval.h"

namespace vla::eval {

struct EvalRun {
  std::string policy_dir;
  std::string head;  // the policy's head kind
  std::uint64_t seed = 0;
  std::optional<OfflineResult> offline;
  std::optional<ClosedLoopResult> closed_loop;
  std::optional<QaEvalResult> qa;
};

nlohmann::json results_json(const EvalRun& run);
// One closed-loop episode as results.json lists it ("wrong_target": the other target's name, ""
// when none, which is all EpisodeResult::wrong_target says).
nlohmann::json episode_json(const EpisodeResult& e);

// Returns the paths written, results.json first.
std::vector<std::filesystem::path> write_report(const std::filesystem::path& out_dir,
                                                const EvalRun& run);

}  // namespace vla::eval
