#include "vla/serve/teleop_routes.h"

#include "vla/core/error.h"
#include "vla/data/episode_dataset.h"
#include "vla/runtime/session_recorder.h"
#include "vla/runtime/teleop_source.h"
#include "vla/serve/json_body.h"

namespace vla::serve {
namespace {

struct Teleop {
  std::shared_ptr<runtime::TeleopSource> source;
  std::shared_ptr<runtime::Session> session;

  // The 404s: not a teleop server, or one without a recorder.
  std::optional<Response> missing(bool need_recorder) const {
    if (!source || !session) {
      return error_response(404,
                            "this server is not in teleop mode: start it with `vla serve "
                            "--teleop`");
    }
    if (need_recorder && !source->recorder()) {
      return error_response(404, "this teleop server has no recorder");
    }
    return std::nullopt;
  }

  // The episode must be running for commands to reach the robot: an idle one starts under the
  // given instruction (the recorder's when it records, else the default).
  void ensure_running(const std::string& instruction) const {
    const runtime::SessionStatus st = session->status();
    if (st.state == runtime::SessionState::kIdle) session->set_instruction(instruction);
  }

  Response status(const Request&) const {
    if (auto r = missing(false)) return *r;
    return json_value_response(runtime::to_json(source->status()));
  }

  Response command(const Request& request) const {
    if (auto r = missing(false)) return *r;
    const nlohmann::json j = parse_json_object(request.body, {"values", "release"});
    if (j.contains("release")) {
      if (!j["release"].is_boolean()) throw_invalid_argument("field 'release' must be a boolean");
      if (j.size() > 1) throw_invalid_argument("send either 'values' or 'release', not both");
      if (j["release"].get<bool>()) source->release();
      return json_value_response({{"ok", true}, {"released", j["release"].get<bool>()}});
    }
    if (!j.contains("values") || !j["values"].is_array()) {
      throw_invalid_argument("field 'values' must be an array of numbers");
    }
    std::vector<double> values;
    for (const nlohmann::json& v : j["values"]) {
      if (!v.is_number()) {
        throw_invalid_argument("field 'values' must hold numbers only, got " + v.dump());
      }
      values.push_back(v.get<double>());
    }
    source->command(values);  // validates: count, finite, bounds
    const std::shared_ptr<runtime::SessionRecorder> rec = source->recorder();
    const std::string recording = rec ? rec->status().instruction : std::string();
    const runtime::SessionStatus st = session->status();
    if (st.state == runtime::SessionState::kDone) {
      throw_invalid_argument("the episode is over (" + st.outcome +
                             "); start a new episode to drive again");
    }
    ensure_running(recording.empty() ? std::string(kTeleopInstruction) : recording);
    return json_value_response(
        {{"ok", true}, {"state", runtime::to_string(session->status().state)}});
  }

  Response record_status(const Request&) const {
    if (auto r = missing(true)) return *r;
    nlohmann::json j = runtime::to_json(source->recorder()->status());
    const runtime::SessionStatus st = session->status();
    j["control_rate_hz"] = st.executor.control.rate_hz;
    j["control_hz"] = session->config().executor.control_hz;
    j["session_state"] = runtime::to_string(st.state);
    return json_value_response(j);
  }

  // Reads a kept episode back from the dataset on disk: what `vla train` will see.
  Response recorded_episode(const Request& request) const {
    if (auto r = missing(true)) return *r;
    auto it = request.query.find("index");
    if (it == request.query.end()) throw_invalid_argument("query 'index' (an episode) is required");
    int index = -1;
    try {
      std::size_t used = 0;
      index = std::stoi(it->second, &used);
      if (used != it->second.size()) index = -1;
    } catch (const std::exception&) {
      index = -1;
    }
    const std::string dir = source->recorder()->status().dir;
    const data::EpisodeReader reader(dir);
    if (index < 0 || index >= reader.size()) {
      return error_response(404, "no episode '" + it->second.substr(0, 32) + "' in " + dir +
                                     " (it holds " + std::to_string(reader.size()) + ")");
    }
    const data::Episode e = reader.read(index);
    return json_value_response({{"index", index},
                                {"instruction", e.instruction},
                                {"seed", e.seed},
                                {"target", e.target},
                                {"success", e.success},
                                {"action_interface", e.action_interface},
                                {"samples", e.num_samples()},
                                {"frames", e.front.size()},
                                {"actions", e.actions},
                                {"timestamps", e.timestamps}});
  }

  Response record(const Request& request) const {
    if (auto r = missing(true)) return *r;
    const nlohmann::json j = parse_json_object(request.body, {"op", "instruction"});
    const std::string op = string_field(j, "op");
    runtime::SessionRecorder& rec = *source->recorder();
    if (op != "start" && j.contains("instruction")) {
      throw_invalid_argument("field 'instruction' goes with op 'start' only");
    }
    nlohmann::json out = {{"ok", true}, {"op", op}};
    if (op == "start") {
      std::string instruction = string_field(j, "instruction");
      if (instruction.empty()) instruction = session->status().instruction;
      if (instruction.empty() || instruction == kTeleopInstruction) {
        throw_invalid_argument(
            "op 'start' needs the task's 'instruction' (what the robot is "
            "being shown to do)");
      }
      runtime::validate_instruction(instruction);
      const runtime::SessionStatus st = session->status();
      if (st.state == runtime::SessionState::kDone) {
        throw_invalid_argument("the episode is over (" + st.outcome +
                               "); start a new episode before recording");
      }
      // Refused (with the reason) before the session's instruction changes.
      if (rec.status().state != runtime::RecorderState::kIdle) {
        rec.start(instruction, st.seed, st.target);
      }
      session->set_instruction(instruction);
      rec.start(instruction, st.seed, st.target);
    } else if (op == "stop") {
      rec.stop();
    } else if (op == "keep") {
      out["episode"] = rec.keep();
    } else if (op == "discard") {
      rec.discard();
    } else {
      throw_invalid_argument("field 'op' must be one of start, stop, keep, discard; got '" + op +
                             "'");
    }
    out["record"] = runtime::to_json(rec.status());
    return json_value_response(out);
  }
};

}  // namespace

void add_teleop_routes(Router& router, std::shared_ptr<runtime::ActionSource> source,
                       std::shared_ptr<runtime::Session> session) {
  auto t = std::make_shared<Teleop>();
  t->source = std::dynamic_pointer_cast<runtime::TeleopSource>(source);
  t->session = std::move(session);
  router.add({"GET", "/v1/teleop", [t](const Request& r) { return t->status(r); }, false, true});
  router.add(
      {"POST", "/v1/teleop/command", [t](const Request& r) { return t->command(r); }, false, true});
  router.add(
      {"GET", "/v1/record", [t](const Request& r) { return t->record_status(r); }, false, true});
  router.add({"GET", "/v1/record/episode", [t](const Request& r) { return t->recorded_episode(r); },
              true, true});
  // keep writes the episode (HDF5, may take a while): off the I/O threads.
  router.add({"POST", "/v1/record", [t](const Request& r) { return t->record(r); }, true, true});
}

}  // namespace vla::serve
