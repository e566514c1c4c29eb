// Where the tabletop env's tasks and annotations come from: the language side's sampler
// (tabletop_tasks.h) and annotator (tabletop_annotations.h), called with the physical world's
// reach region so pushes end where the arm can still work.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "vla/sim/worlds/tabletop/tabletop_scene.h"
#include "vla/sim/worlds/tabletop/tabletop_tasks.h"

namespace vla::sim::tabletop {

// The task of `family` for the scene (throws vla::Error for an unknown family).
TabletopTask make_task(const TabletopScene& scene, const std::string& family, std::uint64_t seed,
                       bool held_out);
// make_task()'s draft, with the template it used: benchmark suites pick the seeds whose episode
// uses a given template.
TaskDraft make_task_draft(const TabletopScene& scene, const std::string& family, std::uint64_t seed,
                          bool held_out);

// Seed 002's four annotation types as JSON: {"caption", "qa": [{"question", "answer", "type"}],
// "rewritten_commands": [...], "context_instruction"}.
nlohmann::json annotation_json(const TabletopScene& scene, const TabletopTask& task,
                               std::uint64_t seed);

}  // namespace vla::sim::tabletop
