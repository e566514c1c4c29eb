// CameraStream: the Session's newest camera frame as JPEG for the camera WebSocket. Encodes
// each frame once, however many viewers there are (the encoded bytes are shared), and only
// when someone asks for it.
#pragma once

#include <memory>
#include <mutex>

#include "vla/runtime/session.h"
#include "vla/serve/websocket_endpoint.h"

namespace vla::serve {

class CameraStream : public FrameSource {
 public:
  explicit CameraStream(std::shared_ptr<runtime::Session> session, int jpeg_quality = 80);
  std::optional<Frame> newer_than(std::uint64_t id) override;

 private:
  std::shared_ptr<runtime::Session> session_;
  int quality_;
  std::mutex mutex_;
  Frame cached_;
};

}  // namespace vla::serve
