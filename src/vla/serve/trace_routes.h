// The console's episode trace as routes (runtime::EpisodeTrace; docs/serve.md, "Plots, timeline
// and replay"):
//   GET /v1/trace?since=N&chunks_since=M&max=K  this episode's ticks with index >= N (at most K,
//                          default kTracePage), chunks with index >= M, all events and the
//                          frame list (EpisodeTrace::to_json); poll with since = the last "next"
//   GET /v1/trace/log      the whole trace as a download (episode-N.json), plus "latency_s":
//                          every chunk's inference latency, and "format"
//   GET /v1/trace/frame?tick=T  the replay frame shown at tick T (the newest kept before it), as
//                          JPEG with X-Frame-Id and X-Tick; 404 before the first frame
//   GET /v1/policy_image   the policy's camera as the policy sees it: the newest frame resized
//                          to ActionSourceInfo::image_width × image_height, as PNG (lossless at
//                          a small size) with X-Frame-Id; 503 before the first frame
// All answer 404 on a server without a session, like the other session endpoints.
#pragma once

#include <cstddef>
#include <memory>

#include "vla/runtime/session.h"
#include "vla/serve/router.h"

namespace vla::serve {

inline constexpr std::size_t kTracePage = 5000;  // ticks per GET /v1/trace

void add_trace_routes(Router& router, std::shared_ptr<runtime::Session> session);

}  // namespace vla::serve
