// The tabletop world's Recording (sim/recording.h): env_kwargs of a tabletop dataset (its task
// list is "families"), every camera, timestamps, the joint-position label with its joint-delta
// (seed 000's q̇) and end-effector-delta versions, the annotations (tabletop_task_source.h) and
// the episode's sound track and scene QA (tabletop_scene_qa.h) — see docs/tabletop.md.
#pragma once

#include "vla/sim/recording.h"

namespace vla::sim::tabletop {

const Recording& tabletop_recording();

}  // namespace vla::sim::tabletop
