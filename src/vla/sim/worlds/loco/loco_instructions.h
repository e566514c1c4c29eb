// The loco tasks' instructions: several phrasings per task, every fourth one held out
// (paraphrase_split.h), so evaluation can ask in words the policy never trained on.
#pragma once

#include <string>
#include <vector>

#include "vla/sim/worlds/loco/loco_layout.h"

namespace vla::sim::loco {

// Every phrasing of `task`, in list order (held-out ones at index % 4 == 3). `side` is the
// container's or cart's side ("left"/"right") for the phrasings that name it.
std::vector<std::string> task_phrasings(LocoTask task, const std::string& side);

}  // namespace vla::sim::loco
