// The openpi-compatible policy-server protocol over WebSocket, as plain byte-in/byte-out
// functions (the WebSocket plumbing is in websocket_session.cpp).
//
//   on connect  server → client: msgpack map of metadata (encode_metadata)
//   request     client → server: msgpack map of observations (decode_policy_request)
//   reply       server → client: msgpack map {"actions": [H, D] float32 ndarray,
//                 "sequence": int, "server_timing": {"infer_ms", "decode_ms", "prev_total_ms"},
//                 + "command": str for JSON-command policies}
//   error       server → client: a text frame "error: <message>"; the connection stays open.
//
// Observation keys (nested maps are flattened with '/', and '.' counts as '/', so
// "observation.images.front", "observation/images/front" and {"observation": {"images":
// {"front": …}}} are the same key). With the "observation/" prefix optional:
//   images/NAME        → camera NAME                     (libvla / LeRobot style)
//   image              → the policy's first camera       (openpi "observation/image")
//   NAME_image         → camera NAME                     (openpi "observation/wrist_image")
//   state              → Observation::state (any numeric dtype, 1-D)
//   prompt | instruction | task → Observation::instruction (str)
//   sequence           → echoed back (int); absent: the connection counts requests
//   seed               → sampling seed (int); absent: 0
// Images are uint8 [H, W, C] (or CHW, or float in [0, 1]). Any other key, a camera the policy
// does not read, or a wrong type is an error naming the key: a silently ignored key would hide
// a client bug.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "vla/runtime/action_source.h"

namespace vla::serve {

struct DecodedPolicyRequest {
  runtime::ActionRequest request;
  bool has_sequence = false;  // the client sent one
};

// Throws vla::Error (invalid argument / unsupported) naming the problem: malformed or truncated
// msgpack, trailing bytes, not a map, unknown keys, wrong dtypes or shapes.
DecodedPolicyRequest decode_policy_request(std::string_view bytes,
                                           const runtime::ActionSourceInfo& info);

struct ServerTiming {
  double infer_ms = 0.0;
  double decode_ms = 0.0;
  double prev_total_ms = -1.0;  // the previous request's total time on this connection
};
// Throws vla::Error (internal) on a non-finite action (non_finite_action): never a NaN on the wire.
std::string encode_policy_reply(const runtime::ActionReply& reply, const ServerTiming& timing);

// Empty when every action of `reply` is a finite number — as float32 too with `as_float32` (the
// dtype of the msgpack reply, where 1e39 becomes Inf) — else a message for the client naming the
// first one that is not. Both endpoints answer such a reply with an error, never with the actions.
std::string non_finite_action(const runtime::ActionReply& reply, bool as_float32);

// The metadata map sent on connect: what the policy reads and writes (str keys).
nlohmann::json policy_metadata(const runtime::ActionSourceInfo& info);
std::string encode_metadata(const nlohmann::json& metadata);

// Throws vla::Error (invalid argument) naming `what` unless `state` has the policy's length
// (a policy without state input takes none).
void check_state_size(const std::vector<double>& state, const runtime::ActionSourceInfo& info,
                      std::string_view what);

// The text of an error frame.
std::string error_frame(std::string_view message);

}  // namespace vla::serve
