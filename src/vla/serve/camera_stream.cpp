#include "vla/serve/camera_stream.h"

namespace vla::serve {

CameraStream::CameraStream(std::shared_ptr<runtime::Session> session, int jpeg_quality)
    : session_(std::move(session)), quality_(jpeg_quality) {}

std::optional<Frame> CameraStream::newer_than(std::uint64_t id) {
  std::uint64_t frame_id = 0;
  std::optional<Image> image = session_->latest_frame(&frame_id);
  if (!image || frame_id <= id) return std::nullopt;
  std::lock_guard lock(mutex_);
  if (!cached_.bytes || cached_.id != frame_id) {
    cached_.id = frame_id;
    cached_.bytes = std::make_shared<const std::string>(encode_jpeg(*image, quality_));
  }
  return cached_;
}

}  // namespace vla::serve
