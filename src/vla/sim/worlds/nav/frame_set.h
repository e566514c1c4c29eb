// The seed-001 frame set of the nav world (Table 4.1 composition by default): per target,
// frames in the four label categories, each placed by geometry and then re-labelled from the
// rendered state (projection + occlusion), so a frame's label is what the camera actually shows.
// collect/frame_recorder.h records it through the world's Recording (nav_recording.h).
#pragma once

#include <memory>
#include <string>

#include "vla/sim/recording.h"
#include "vla/sim/worlds/nav/nav_env.h"

namespace vla::sim::nav {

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

// The range of the "rotate_from_m" setting (metres): the rotate-left/right frames' nearest
// camera distance; they reach out to 4 m. 0.7 (the default) keeps the default set as it was;
// nearer values add off-centre views close to the target, where a closed-loop JSON policy must
// turn before it stops (the stop frames are all centred).
constexpr double kMinRotateFromM = 0.2, kMaxRotateFromM = 3.5, kDefaultRotateFromM = 0.7;

// The seed's file-name convention for one frame (index is 1-based per target and category;
// stop and move-forward frames share one counter since they share the pattern).
std::string frame_file_name(NavCategory category, const std::string& target, double distance_m,
                            int index);

// The generator. Options: targets (default trash_bin, ball, medkit), frames (split evenly over
// the targets in Table 4.1 proportions) or counts by category name (no_target, stop, move_forward,
// rotate_left, rotate_right; unnamed ones are 0), settings {"rotate_from_m"}. Each frame's facts:
// {"category", "distance_m", "bearing_rad", "visible"} of the goal's view. Throws vla::Error
// (invalid argument) for an unknown target, category or setting, or a rotate_from_m outside
// [kMinRotateFromM, kMaxRotateFromM].
std::unique_ptr<FrameSet> make_frame_set(const FrameSetOptions& options);

}  // namespace vla::sim::nav
