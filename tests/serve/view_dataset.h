// A small dataset folder with every kind `vla view` shows, written with the data module's own
// writers: two episodes (EpisodeWriter: two cameras + depth + sound + annotations in the first,
// one camera and nothing else in the second), a seed-001 frame set (write_frame_csv + PNGs) and
// a scene QA set (write_qa_csv). Its contents follow from the formulas below, so the tests can
// say what every endpoint and every drawn element must show. Used by view_test.cpp and by
// make_view_dataset (the browser test's fixture).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "vla/data/episode_dataset.h"
#include "vla/data/frame_dataset.h"

namespace vla::serve::testing {

inline constexpr int kViewWidth = 64;
inline constexpr int kViewHeight = 48;
inline constexpr int kViewAudioRateHz = 16000;

// Episode `index` (0 or 1) exactly as write_view_dataset stores it.
data::Episode view_episode(int index);
// The frame set's rows, in file order; categories by file name: 3 move_forward, 2 stop,
// 2 rotate_left, 1 rotate_right, 2 no_target.
std::vector<data::FrameRecord> view_frame_records();
// The pixels of frame-set image `i` (row i of view_frame_records()).
Image view_frame_image(int i);
// Writes the episodes (env_args: the nav world, twist), labels.csv + images/ and qa.csv into
// `dir`, which must be empty or absent.
void write_view_dataset(const std::filesystem::path& dir);

}  // namespace vla::serve::testing
