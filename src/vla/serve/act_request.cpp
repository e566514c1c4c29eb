#include "vla/serve/act_request.h"

#include <algorithm>
#include <cmath>

#include "vla/core/error.h"
#include "vla/serve/base64.h"
#include "vla/serve/json_body.h"
#include "vla/serve/policy_protocol.h"

namespace vla::serve {

runtime::ActionRequest parse_act_request(const std::string& body,
                                         const runtime::ActionSourceInfo& info,
                                         const ImageLimits& limits) {
  const nlohmann::json j = parse_json_object(
      body, {"images", "instruction", "state", "seed", "sequence", "think", "thought"});
  runtime::ActionRequest request;
  Observation& obs = request.observation;

  const auto images = j.find("images");
  if (images == j.end() || !images->is_object()) {
    throw_invalid_argument("field 'images' must be an object of camera name → base64 image");
  }
  for (const auto& [camera, value] : images->items()) {
    if (std::find(info.cameras.begin(), info.cameras.end(), camera) == info.cameras.end()) {
      std::string list;
      for (const auto& c : info.cameras) list += (list.empty() ? "" : ", ") + c;
      throw_invalid_argument("images: camera '" + camera +
                             "' is not read by this policy (it reads: " + list + ")");
    }
    const std::string what = "images." + camera;
    if (!value.is_string()) throw_invalid_argument(what + " must be a base64 string");
    obs.images[camera] = decode_uploaded_image(
        base64_decode(value.get_ref<const std::string&>(), what), what, limits);
  }
  for (const auto& camera : info.cameras) {
    if (!obs.images.count(camera)) {
      throw_invalid_argument("images: camera '" + camera + "' is missing");
    }
  }

  obs.instruction = string_field(j, "instruction");
  runtime::validate_instruction(obs.instruction);

  if (const auto state = j.find("state"); state != j.end() && !state->is_null()) {
    if (!state->is_array()) throw_invalid_argument("field 'state' must be an array of numbers");
    for (const auto& v : *state) {
      if (!v.is_number()) throw_invalid_argument("field 'state' must be an array of numbers");
      const double x = v.get<double>();
      if (!std::isfinite(x)) {
        throw_invalid_argument("field 'state': element " + std::to_string(obs.state.size()) +
                               " is not a finite number");
      }
      obs.state.push_back(x);
    }
  }
  check_state_size(obs.state, info, "state");
  request.seed = uint_field(j, "seed", 0);
  request.sequence = uint_field(j, "sequence", 0);
  // Think before acting: the client keeps the answer and sends it back to skip reasoning.
  if (const auto think = j.find("think"); think != j.end() && !think->is_null()) {
    if (!think->is_boolean()) throw_invalid_argument("field 'think' must be true or false");
    request.think = think->get<bool>();
  }
  request.thought = string_field(j, "thought");
  if (!request.thought.empty()) {
    if (!request.think) throw_invalid_argument("field 'thought' needs \"think\": true");
    runtime::validate_instruction(request.thought);  // the same text rules
  }
  return request;
}

nlohmann::json act_reply_json(const runtime::ActionReply& reply) {
  nlohmann::json out = {{"sequence", reply.sequence},
                        {"actions", reply.actions},
                        {"horizon", reply.actions.size()},
                        {"action_dim", reply.actions.empty() ? 0 : reply.actions.front().size()},
                        {"dt_s", reply.dt_s},
                        {"latency_ms", reply.latency_s * 1e3}};
  if (reply.thought_fresh || !reply.thought.empty()) {  // a think request
    out["thought"] = reply.thought;
    out["thought_fresh"] = reply.thought_fresh;
  }
  if (!reply.command_text.empty()) {
    out["command_text"] = reply.command_text;
    out["command"] = nlohmann::json::parse(reply.command_text, nullptr, /*allow_exceptions=*/false);
  }
  return out;
}

}  // namespace vla::serve
