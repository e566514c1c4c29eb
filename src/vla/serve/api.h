// Api: the REST endpoints of `vla serve` as Router routes, over an ActionSource and (optionally)
// a runtime::Session driving a robot. Beast-free: the HTTP server only dispatches to these.
//
//   GET  /, /app.js, ...  the embedded web UI (no token needed: it holds no data)
//   GET  /healthz         {"status": "ok"}                          (no token)
//   GET  /metrics         Prometheus text                           (no token)
//   POST /v1/act          one inference, stateless (act_request.h)  [blocking: worker pool]
//   POST /v1/instruction  {"instruction": "..."} → starts / changes the episode's task
//   POST /v1/estop        {"reason"?: "..."} → latches the safety layer's e-stop
//   POST /v1/reset        {} → releases the e-stop latch into "held": the robot stays stopped
//   POST /v1/start        {} → the operator's start after a reset (400 while latched / no task)
//   POST /v1/episode      {"seed"?, "target"?, "instruction"?} → new episode  [blocking]
//   GET  /v1/status       the session's status (runtime::to_json) + "server"
//   GET  /v1/scene        map data: room, objects, robot pose and path (Robot::scene), and
//                         "cameras": the world's cameras (Session::cameras)
//   GET  /v1/camera       ?name=NAME: that camera's newest frame as JPEG (no name: the policy's
//                         camera; 404 for a camera the world has not, 503 before its first frame)
//   GET  /v1/episodes     {"episodes": [runtime::to_json(EpisodeRecord)...] oldest first (the
//                         last kMaxEpisodeRecords), "total", "successes", "success_rate"}
//   GET  /v1/info         the action source's info and the protocol metadata, plus the model
//                         card fields ActionSourceInfo carries
//   GET  /v1/trace, /v1/trace/log, /v1/trace/frame, /v1/policy_image  the episode's trace for
//                         the console's plots, timeline and replay (trace_routes.h)
//   GET /v1/audio, /v1/sounds, POST /v1/sound  the microphone panel and "play a sound"
//                         (audio_routes.h)
// Session endpoints answer 404 when the server runs without a session (policy server only).
#pragma once

#include <chrono>
#include <memory>

#include "vla/runtime/action_source.h"
#include "vla/runtime/session.h"
#include "vla/serve/image_upload.h"
#include "vla/serve/metrics.h"
#include "vla/serve/router.h"

namespace vla::serve {

class CameraStreams;

class Api {
 public:
  Api(std::shared_ptr<runtime::ActionSource> source, std::shared_ptr<runtime::Session> session,
      Metrics& metrics, ImageLimits image_limits = {});
  // Every route above (and one GET route per embedded web asset).
  Router make_router() const;
  // The camera WebSocket's endpoint (the same JPEG caches as GET /v1/camera); null without a
  // session.
  std::shared_ptr<CameraStreams> camera_streams() const { return cameras_; }

 private:
  Response act(const Request& request) const;
  Response instruction(const Request& request) const;
  Response estop(const Request& request) const;
  Response reset(const Request& request) const;
  Response start(const Request& request) const;
  Response episode(const Request& request) const;
  Response speed(const Request& request) const;
  Response status(const Request& request) const;
  Response scene(const Request& request) const;
  Response episodes(const Request& request) const;
  Response info(const Request& request) const;
  Response camera(const Request& request) const;
  runtime::Session& session() const;  // throws a 404-mapped error when there is none

  std::shared_ptr<runtime::ActionSource> source_;
  std::shared_ptr<runtime::Session> session_;
  std::shared_ptr<CameraStreams> cameras_;  // null without a session
  runtime::ActionSourceInfo info_;
  Metrics& metrics_;
  ImageLimits image_limits_;
  std::chrono::steady_clock::time_point started_;
};

}  // namespace vla::serve
