// Records the seed-001 frame dataset from the `nav` world (Table 4.1 composition by default):
// per target, frames in the four label categories, each placed by geometry and then
// re-labelled from the rendered state (projection + occlusion), so a frame's label is what the
// camera actually shows.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "vla/data/frame_dataset.h"
#include "vla/sim/worlds/nav/nav_env.h"

namespace vla::collect {

struct FrameCounts {  // per target (Table 4.1)
  int no_target = 100;
  int stop = 50;
  int move_forward = 100;
  int rotate_left = 50;
  int rotate_right = 50;
  int total() const { return no_target + stop + move_forward + rotate_left + rotate_right; }
  // Splits `total_per_target` in Table 4.1's proportions (2 : 1 : 2 : 1 : 1).
  static FrameCounts proportional(int total_per_target);
};

// The range FrameRecorderOptions::rotate_from_m accepts (metres).
constexpr double kMinRotateFromM = 0.2, kMaxRotateFromM = 3.5;

struct FrameRecorderOptions {
  std::vector<std::string> targets = {"trash_bin", "ball", "medkit"};
  FrameCounts counts;
  std::uint64_t seed = 0;
  bool held_out_instructions = false;
  // Nearest camera distance (m) of the rotate-left/right frames; they reach out to 4 m. 0.7 keeps
  // the default set as it was; nearer values add off-centre views close to the target, where a
  // closed-loop JSON policy must turn before it stops (the stop frames are all centred).
  double rotate_from_m = 0.7;
  sim::nav::NavConfig env;
  std::function<void(int done, int total)> progress;  // optional
};

struct RecordedFrame {
  data::FrameRecord record;
  sim::nav::NavCategory category;
  sim::nav::TargetView view;
};

// Writes DIR/images/*.png and DIR/labels.csv; returns the frames with their geometry. Throws
// vla::Error (kInvalidArgument) for a rotate_from_m outside [kMinRotateFromM, kMaxRotateFromM].
std::vector<RecordedFrame> record_frame_dataset(const std::filesystem::path& dir,
                                                const FrameRecorderOptions& options);

// The seed's file-name convention for one frame (index is 1-based per target and category;
// stop and move-forward frames share one counter since they share the pattern).
std::string frame_file_name(sim::nav::NavCategory category, const std::string& target,
                            double distance_m, int index);

}  // namespace vla::collect
