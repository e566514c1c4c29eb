// The teleoperation endpoints of `vla serve --teleop` (docs/teleop.md), over the session's
// runtime::TeleopSource and its SessionRecorder. Registered by Api::make_router; on a server
// whose action source is a policy they answer 404 saying so.
//
//   GET  /v1/teleop           the command space (interface, names, bounds), the latest command,
//                             its age and the dead-man timeout
//   POST /v1/teleop/command   {"values": [...]} in the command space: the operator's command,
//                             counted for deadman_s; {"release": true}: stop at once. The first
//                             command of an idle episode starts it under the recorder's or a
//                             default instruction, so driving needs no Send first.
//   GET  /v1/record           the recorder's status (samples, rate_hz, episodes kept, dataset)
//                             with the executor's measured control_rate_hz beside it
//   POST /v1/record           {"op": "start", "instruction": "..."} | {"op": "stop"} |
//                             {"op": "keep"} | {"op": "discard"}
//   GET  /v1/record/episode   ?index=N: episode N read back from the dataset on disk
//                             (instruction, samples, frames, actions, timestamps)
// Every body is validated (parse_json_object: unknown fields, bad JSON); a wrong value count,
// a non-number, NaN-like or out-of-range value, a bad op or instruction answers 400 with the
// reason, and changes nothing.
#pragma once

#include <memory>

#include "vla/runtime/action_source.h"
#include "vla/runtime/session.h"
#include "vla/serve/router.h"

namespace vla::serve {

// The instruction an episode driven before any recording runs under.
inline constexpr const char* kTeleopInstruction = "teleoperated by a person";

void add_teleop_routes(Router& router, std::shared_ptr<runtime::ActionSource> source,
                       std::shared_ptr<runtime::Session> session);

}  // namespace vla::serve
