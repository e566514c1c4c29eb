// The seed-001 frame set (data/frame_dataset.h: labels.csv + images/) as `vla view` lists it:
// each row with the category its file name encodes and the command's "action", filtered by
// either and by text in the instruction.
#pragma once

#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/data/frame_dataset.h"

namespace vla::serve {

// The file-name category (docs/datasets.md, "Frame dataset"): "no_target", "stop",
// "move_forward", "rotate_left", "rotate_right", "dagger" (DAgger frames), or "other".
// Stop and move-forward frames share the "<d>_from_<target>_<i>" form; a stop's command is
// move 0.0, which is how the two are told apart.
std::string frame_category(const data::FrameRecord& record);
// The command's "action" ("move", "rotate"), or "invalid" when the output is no JSON command.
std::string frame_action(const data::FrameRecord& record);

struct FrameFilter {
  std::string category;  // "" = any
  std::string action;    // "" = any
  std::string text;      // case-insensitive substring of the instruction; "" = any
  std::size_t offset = 0;
  std::size_t limit = 200;
};

// {"total", "count", "offset", "categories": {name: n}, "actions": {name: n},
//  "items": [{"name", "instruction", "output", "category", "action"}]}: count rows match,
// items are the matching rows from offset on (at most limit); categories and actions count all
// rows, so a page can offer every filter whatever is selected.
nlohmann::json filter_frames(const std::vector<data::FrameRecord>& records,
                             const FrameFilter& filter);

}  // namespace vla::serve
