// The session's cameras for the camera WebSocket and GET /v1/camera.
//
//   CameraStream  — one camera's newest frame as JPEG. Encodes each frame once, however many
//                   viewers there are (the encoded bytes are shared), and only when asked.
//   CameraStreams — the /v1/camera endpoint: ?name=NAME picks a camera of the session
//                   (Session::cameras()); no name = the policy's camera, as before there were
//                   several. An unknown name is a vla::Error naming the cameras there are.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "vla/runtime/session.h"
#include "vla/serve/websocket_endpoint.h"

namespace vla::serve {

class CameraStream : public FrameSource {
 public:
  // `camera` "" = the policy's camera (Session::latest_frame).
  CameraStream(std::shared_ptr<runtime::Session> session, std::string camera = "",
               int jpeg_quality = 80);
  std::optional<Frame> newer_than(std::uint64_t id) override;

 private:
  std::shared_ptr<runtime::Session> session_;
  std::string camera_;
  int quality_;
  std::mutex mutex_;
  Frame cached_;
};

class CameraStreams : public StreamEndpoint {
 public:
  explicit CameraStreams(std::shared_ptr<runtime::Session> session, int jpeg_quality = 80);
  std::shared_ptr<FrameSource> open(const Request& upgrade) override;
  // The stream of camera `name` ("" = the policy's); throws vla::Error (invalid argument)
  // naming the session's cameras when it has none of that name.
  std::shared_ptr<CameraStream> camera(const std::string& name) const;

 private:
  std::shared_ptr<CameraStream> policy_camera_;
  std::map<std::string, std::shared_ptr<CameraStream>> by_name_;
  std::string names_;  // "overhead, front", for messages
};

// The camera a request names (its "name" query parameter, "" when absent).
std::string camera_query(const Request& request);

}  // namespace vla::serve
