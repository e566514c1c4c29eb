// POST /v1/act: the REST form of one inference, for clients that bring their own robot.
// Stateless for the client: each request carries everything (images, instruction, state, seed).
//
// Request (JSON object; unknown fields are refused):
//   {"images": {"front": "<base64 PNG or JPEG>", ...},   every camera the policy reads
//    "instruction": "go to the red ball",                 UTF-8, see validate_instruction
//    "state": [x, y, yaw, v, omega],                      when the policy reads state
//    "seed": 7, "sequence": 12}                           optional, default 0
// Reply: {"sequence", "actions": [[...]] (H rows of D), "horizon", "action_dim", "dt_s",
//         "latency_ms", and for JSON-command policies "command" (the parsed object) and
//         "command_text"}.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vla/runtime/action_source.h"
#include "vla/serve/image_upload.h"

namespace vla::serve {

// Throws vla::Error (invalid argument) naming the field that is wrong.
runtime::ActionRequest parse_act_request(const std::string& body,
                                         const runtime::ActionSourceInfo& info,
                                         const ImageLimits& limits = {});

nlohmann::json act_reply_json(const runtime::ActionReply& reply);

}  // namespace vla::serve
