#include "vla/serve/trace_routes.h"

#include <charconv>
#include <string>

#include "vla/core/error.h"
#include "vla/core/image.h"

namespace vla::serve {
namespace {

// A non-negative integer query parameter; `fallback` when absent, vla::Error when malformed.
std::int64_t int_query(const Request& request, const std::string& name, std::int64_t fallback) {
  const auto it = request.query.find(name);
  if (it == request.query.end() || it->second.empty()) return fallback;
  std::int64_t value = 0;
  const char* end = it->second.data() + it->second.size();
  const auto [ptr, ec] = std::from_chars(it->second.data(), end, value);
  if (ec != std::errc() || ptr != end || value < 0) {
    throw_invalid_argument("query parameter '" + name + "' must be a non-negative integer");
  }
  return value;
}

Response trace(const runtime::Session& session, const Request& request) {
  const std::int64_t since = int_query(request, "since", 0);
  const std::int64_t chunks_since = int_query(request, "chunks_since", 0);
  const auto max = static_cast<std::size_t>(
      std::max<std::int64_t>(1, int_query(request, "max", static_cast<std::int64_t>(kTracePage))));
  return json_value_response(
      session.trace().to_json(since, chunks_since, std::min(max, kTracePage)));
}

Response trace_log(const runtime::Session& session) {
  nlohmann::json j = session.trace().to_json(0, 0, runtime::EpisodeTrace::kMaxTicks + 1);
  nlohmann::json latency = nlohmann::json::array();
  for (const nlohmann::json& c : j["chunks"]) latency.push_back(c["latency_s"]);
  j["latency_s"] = std::move(latency);
  j["format"] = "libvla episode trace 1";
  j["source"] = {{"head", session.source()->info().head},
                 {"dt_s", session.source()->info().dt_s},
                 {"world", session.config().world}};
  Response res = json_value_response(j);
  res.headers["Content-Disposition"] = "attachment; filename=\"episode-" +
                                       std::to_string(j["episode"].get<std::int64_t>()) + ".json\"";
  res.headers["Cache-Control"] = "no-store";
  return res;
}

Response trace_frame(const runtime::Session& session, const Request& request) {
  const std::int64_t tick = int_query(request, "tick", session.trace().ticks_total());
  const std::shared_ptr<const runtime::TraceFrame> frame = session.trace().frame_at(tick);
  if (!frame) return error_response(404, "no frame recorded in this episode yet");
  Response res;
  res.content_type = "image/jpeg";
  res.body = *frame->jpeg;
  res.headers["Cache-Control"] = "no-store";
  res.headers["X-Frame-Id"] = std::to_string(frame->id);
  res.headers["X-Tick"] = std::to_string(frame->tick);
  return res;
}

Response policy_image(const runtime::Session& session) {
  std::uint64_t id = 0;
  std::optional<Image> frame = session.latest_frame(&id);
  if (!frame) {
    Response busy = error_response(503, "no frame from the policy's camera yet; retry");
    busy.headers["Retry-After"] = "1";
    return busy;
  }
  const runtime::ActionSourceInfo info = session.source()->info();
  Image seen = std::move(*frame);
  if (info.image_width > 0 && info.image_height > 0 &&
      (seen.width != info.image_width || seen.height != info.image_height)) {
    seen = resize(seen, info.image_width, info.image_height);  // as the policy resizes it
  }
  Response res;
  res.content_type = "image/png";
  res.body = encode_png(seen);
  res.headers["Cache-Control"] = "no-store";
  res.headers["X-Frame-Id"] = std::to_string(id);
  res.headers["X-Image-Size"] = std::to_string(seen.width) + "x" + std::to_string(seen.height);
  return res;
}

}  // namespace

void add_trace_routes(Router& router, std::shared_ptr<runtime::Session> session) {
  // Each handler holds the session alive for the request; none exists on a policy-only server.
  const auto route = [&](const std::string& path, auto body) {
    router.add({"GET", path,
                [session, body](const Request& request) -> Response {
                  if (!session) {
                    return error_response(
                        404, "this server runs without a robot session (policy server only)");
                  }
                  return body(*session, request);
                },
                false, true});
  };
  route("/v1/trace", [](const runtime::Session& s, const Request& r) { return trace(s, r); });
  route("/v1/trace/log", [](const runtime::Session& s, const Request&) { return trace_log(s); });
  route("/v1/trace/frame",
        [](const runtime::Session& s, const Request& r) { return trace_frame(s, r); });
  route("/v1/policy_image",
        [](const runtime::Session& s, const Request&) { return policy_image(s); });
}

}  // namespace vla::serve
