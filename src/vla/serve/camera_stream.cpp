#include "vla/serve/camera_stream.h"

#include "vla/core/error.h"

namespace vla::serve {

CameraStream::CameraStream(std::shared_ptr<runtime::Session> session, std::string camera,
                           int jpeg_quality)
    : session_(std::move(session)), camera_(std::move(camera)), quality_(jpeg_quality) {}

std::optional<Frame> CameraStream::newer_than(std::uint64_t id) {
  std::uint64_t frame_id = 0;
  std::optional<Image> image = session_->latest_frame(camera_, &frame_id);
  if (!image || frame_id <= id) return std::nullopt;
  std::lock_guard lock(mutex_);
  if (!cached_.bytes || cached_.id != frame_id) {
    cached_.id = frame_id;
    cached_.bytes = std::make_shared<const std::string>(encode_jpeg(*image, quality_));
  }
  return cached_;
}

CameraStreams::CameraStreams(std::shared_ptr<runtime::Session> session, int jpeg_quality)
    : policy_camera_(std::make_shared<CameraStream>(session, "", jpeg_quality)) {
  for (const runtime::SessionCamera& c : session->cameras()) {
    by_name_[c.name] = std::make_shared<CameraStream>(session, c.name, jpeg_quality);
    names_ += (names_.empty() ? "" : ", ") + c.name;
  }
}

std::shared_ptr<FrameSource> CameraStreams::open(const Request& upgrade) {
  return camera(camera_query(upgrade));
}

std::shared_ptr<CameraStream> CameraStreams::camera(const std::string& name) const {
  if (name.empty()) return policy_camera_;
  auto it = by_name_.find(name);
  if (it == by_name_.end()) {
    throw_invalid_argument("no camera '" + name.substr(0, 64) + "' in this world (cameras: " +
                           (names_.empty() ? std::string("none") : names_) + ")");
  }
  return it->second;
}

std::string camera_query(const Request& request) {
  auto it = request.query.find("name");
  return it == request.query.end() ? std::string() : it->second;
}

}  // namespace vla::serve
