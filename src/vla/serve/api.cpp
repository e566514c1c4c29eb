#include "vla/serve/api.h"

#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/serve/act_request.h"
#include "vla/serve/audio_routes.h"
#include "vla/serve/camera_stream.h"
#include "vla/serve/json_body.h"
#include "vla/serve/policy_protocol.h"
#include "vla/serve/teleop_routes.h"
#include "vla/serve/trace_routes.h"
#include "vla/serve/web_routes.h"

namespace vla::serve {

namespace {

// Thrown when a session endpoint is called on a server without a session; mapped to 404.
struct NoSession {};

Response with_session(const std::function<Response()>& body) {
  try {
    return body();
  } catch (const NoSession&) {
    return error_response(404, "this server runs without a robot session (policy server only)");
  }
}

}  // namespace

Api::Api(std::shared_ptr<runtime::ActionSource> source, std::shared_ptr<runtime::Session> session,
         Metrics& metrics, ImageLimits image_limits)
    : source_(std::move(source)),
      session_(std::move(session)),
      info_(source_->info()),
      metrics_(metrics),
      image_limits_(image_limits),
      started_(std::chrono::steady_clock::now()) {
  if (session_) {
    cameras_ = std::make_shared<CameraStreams>(session_);
    std::weak_ptr<runtime::Session> weak = session_;
    metrics_.add_gauge_source("vla_session", [weak]() -> nlohmann::json {
      auto s = weak.lock();
      if (!s) return nlohmann::json::object();
      nlohmann::json j = runtime::to_json(s->status());
      j.erase("source");  // constants, not gauges
      return j;
    });
  }
}

runtime::Session& Api::session() const {
  if (!session_) throw NoSession{};
  return *session_;
}

Router Api::make_router() const {
  Router r;
  add_web_asset_routes(r, "/index.html");
  add_trace_routes(r, session_);  // GET /v1/trace, /v1/trace/log, /v1/trace/frame, /v1/policy_image
  add_audio_routes(r, session_);  // GET /v1/audio, /v1/sounds, POST /v1/sound
  r.add({"GET", "/healthz",
         [](const Request&) {
           return json_value_response({{"status", "ok"}});
         },
         false, false});
  r.add({"GET", "/metrics",
         [this](const Request&) {
           Response res;
           res.content_type = "text/plain; version=0.0.4; charset=utf-8";
           res.body = metrics_.render();
           return res;
         },
         false, false});
  const auto bind = [this](Response (Api::*f)(const Request&) const) {
    return [this, f](const Request& req) { return (this->*f)(req); };
  };
  r.add({"POST", "/v1/act", bind(&Api::act), true, true});
  r.add({"POST", "/v1/instruction", bind(&Api::instruction), false, true});
  r.add({"POST", "/v1/estop", bind(&Api::estop), false, true});
  r.add({"POST", "/v1/reset", bind(&Api::reset), false, true});
  r.add({"POST", "/v1/start", bind(&Api::start), false, true});
  r.add({"POST", "/v1/episode", bind(&Api::episode), true, true});
  r.add({"POST", "/v1/speed", bind(&Api::speed), false, true});
  r.add({"GET", "/v1/status", bind(&Api::status), false, true});
  r.add({"GET", "/v1/scene", bind(&Api::scene), false, true});
  r.add({"GET", "/v1/episodes", bind(&Api::episodes), false, true});
  r.add({"GET", "/v1/camera", bind(&Api::camera), true, true});
  r.add({"GET", "/v1/info", bind(&Api::info), false, true});
  add_teleop_routes(r, source_, session_);  // /v1/teleop, /v1/record (404 unless --teleop)
  return r;
}

Response Api::act(const Request& request) const {
  const runtime::ActionRequest parsed = parse_act_request(request.body, info_, image_limits_);
  runtime::ActionReply reply = source_->infer(parsed);
  reply.sequence = parsed.sequence;
  metrics_.observe("vla_act_infer_seconds", "", reply.latency_s);
  // JSON has no NaN: nlohmann would write null, which a client could take for an action.
  if (const std::string bad = non_finite_action(reply, /*as_float32=*/false); !bad.empty()) {
    log::warn("serve: POST /v1/act: {}", bad);
    return error_response(500, bad);
  }
  return json_value_response(act_reply_json(reply));
}

Response Api::instruction(const Request& request) const {
  return with_session([&] {
    const nlohmann::json j = parse_json_object(request.body, {"instruction"});
    const std::string text = string_field(j, "instruction");
    session().set_instruction(text);
    return json_value_response({{"ok", true}, {"instruction", text}});
  });
}

Response Api::estop(const Request& request) const {
  return with_session([&] {
    const nlohmann::json j = parse_json_object(request.body, {"reason"}, /*empty_ok=*/true);
    std::string reason = string_field(j, "reason", "operator e-stop (HTTP)");
    if (reason.size() > 200) throw_invalid_argument("field 'reason' is longer than 200 bytes");
    session().estop(reason);
    return json_value_response({{"ok", true}, {"estopped", true}});
  });
}

Response Api::reset(const Request& request) const {
  return with_session([&] {
    parse_json_object(request.body, {}, /*empty_ok=*/true);
    runtime::Session& s = session();
    s.reset_estop();
    // Released, not restarted: the robot stays stopped until POST /v1/start.
    const runtime::SafetySnapshot safety = s.status().safety;
    return json_value_response({{"ok", true}, {"estopped", safety.latched}, {"held", safety.held}});
  });
}

Response Api::start(const Request& request) const {
  return with_session([&] {
    parse_json_object(request.body, {}, /*empty_ok=*/true);
    session().start();
    return json_value_response(
        {{"ok", true}, {"state", runtime::to_string(session().status().state)}});
  });
}

Response Api::episode(const Request& request) const {
  return with_session([&] {
    const nlohmann::json j =
        parse_json_object(request.body, {"seed", "target", "instruction"}, /*empty_ok=*/true);
    runtime::Session& s = session();
    const std::uint64_t seed = uint_field(j, "seed", s.status().seed + 1);
    const std::string target = string_field(j, "target");
    const std::string instruction = string_field(j, "instruction");
    if (!instruction.empty()) runtime::validate_instruction(instruction);
    s.new_episode(seed, target);
    if (!instruction.empty()) s.set_instruction(instruction);
    const runtime::SessionStatus st = s.status();
    return json_value_response(
        {{"ok", true}, {"episode", st.episode}, {"seed", st.seed}, {"target", st.target}});
  });
}

Response Api::speed(const Request& request) const {
  return with_session([&] {
    const nlohmann::json j = parse_json_object(request.body, {"faster_than_real_time"});
    const auto field = j.find("faster_than_real_time");
    if (field == j.end() || !field->is_boolean()) {
      throw_invalid_argument("\"faster_than_real_time\" must be true or false");
    }
    session().set_faster_than_real_time(field->get<bool>());
    return json_value_response({{"ok", true}, {"faster_than_real_time", field->get<bool>()}});
  });
}

Response Api::status(const Request&) const {
  return with_session([&] {
    nlohmann::json j = runtime::to_json(session().status());
    j["server"] = {
        {"uptime_s",
         std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()}};
    return json_value_response(std::move(j));
  });
}

Response Api::scene(const Request&) const {
  return with_session([&] { return json_value_response(session().scene()); });
}

Response Api::episodes(const Request&) const {
  return with_session([&] {
    std::size_t total = 0;
    const std::vector<runtime::EpisodeRecord> list = session().episodes(&total);
    nlohmann::json rows = nlohmann::json::array();
    int successes = 0;
    for (const runtime::EpisodeRecord& e : list) {
      rows.push_back(runtime::to_json(e));
      if (e.success) ++successes;
    }
    // The rate over the rows listed (the capped window), so the table and the rate agree.
    const double rate = list.empty() ? 0.0 : static_cast<double>(successes) / list.size();
    return json_value_response({{"episodes", std::move(rows)},
                                {"total", total},
                                {"listed", list.size()},
                                {"successes", successes},
                                {"success_rate", rate}});
  });
}

Response Api::camera(const Request& request) const {
  return with_session([&] {
    session();
    const std::string name = camera_query(request);
    std::shared_ptr<CameraStream> stream;
    try {
      stream = cameras_->camera(name);
    } catch (const Error& e) {
      return error_response(404, e.what());
    }
    std::optional<Frame> frame = stream->newer_than(0);
    if (!frame) {
      Response busy =
          error_response(503, "no frame from camera '" +
                                  (name.empty() ? std::string("(policy)") : name) + "' yet; retry");
      busy.headers["Retry-After"] = "1";
      return busy;
    }
    Response res;
    res.content_type = "image/jpeg";
    res.body = *frame->bytes;
    res.headers["Cache-Control"] = "no-store";
    res.headers["X-Frame-Id"] = std::to_string(frame->id);
    return res;
  });
}

Response Api::info(const Request&) const {
  return json_value_response(policy_metadata(info_));
}

}  // namespace vla::serve
