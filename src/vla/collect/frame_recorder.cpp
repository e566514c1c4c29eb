#include "vla/collect/frame_recorder.h"

#include "vla/core/error.h"
#include "vla/core/image.h"

namespace vla::collect {

std::vector<RecordedFrame> record_frame_dataset(const std::filesystem::path& dir,
                                                const sim::World& world,
                                                const FrameRecorderOptions& options) {
  const std::unique_ptr<sim::FrameSet> set = world.recording().frame_set(options);
  if (!set) throw_invalid_argument("the " + world.name() + " world has no frame dataset");
  const auto images = dir / data::kFrameImageDir;
  std::filesystem::create_directories(images);
  const int total = set->size();
  std::vector<RecordedFrame> frames;
  set->generate([&](sim::StillFrame frame) {
    RecordedFrame f;
    f.record.image_file_name = frame.file_name;
    f.record.instruction = frame.instruction;
    f.record.output = frame.label;
    f.facts = std::move(frame.facts);
    write_png(images / frame.file_name, frame.image);
    frames.push_back(std::move(f));
    if (options.progress) options.progress(static_cast<int>(frames.size()), total);
  });
  std::vector<data::FrameRecord> records;
  records.reserve(frames.size());
  for (const auto& f : frames) records.push_back(f.record);
  data::write_frame_csv(dir / data::kFrameCsvName, records);
  return frames;
}

}  // namespace vla::collect
