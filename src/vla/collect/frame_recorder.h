// Records a world's frame dataset (seed 001's CSV + PNG; nav: Table 4.1 composition by
// default) from its generator (sim/recording.h: Recording::frame_set; nav's places each frame by
// geometry and labels it from the rendered state, sim/worlds/nav/frame_set.h).
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "vla/data/frame_dataset.h"
#include "vla/sim/recording.h"
#include "vla/sim/world.h"

namespace vla::collect {

struct FrameRecorderOptions : sim::FrameSetOptions {
  std::function<void(int done, int total)> progress;  // optional, after every frame
};

struct RecordedFrame {
  data::FrameRecord record;
  nlohmann::json facts;  // what decided the label (sim::StillFrame::facts)
};

// Writes DIR/images/*.png and DIR/labels.csv; returns the frames with their facts. Throws
// vla::Error (invalid argument) before anything is written when the world has no frame
// dataset or its generator refuses an option.
std::vector<RecordedFrame> record_frame_dataset(const std::filesystem::path& dir,
                                                const sim::World& world,
                                                const FrameRecorderOptions& options);

}  // namespace vla::collect
