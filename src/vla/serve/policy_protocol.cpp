#include "vla/serve/policy_protocol.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <msgpack.hpp>
#include <vector>

#include "vla/core/error.h"
#include "vla/serve/msgpack_numpy.h"

namespace vla::serve {

namespace {

// Hard bounds on what one message may declare, checked by the msgpack parser itself before it
// allocates: maps and arrays stay small (observations are a handful of keys), strings are
// instructions, bins are images.
msgpack::unpack_limit request_limits(std::size_t bytes) {
  return msgpack::unpack_limit(/*array=*/1024, /*map=*/256, /*str=*/1 << 20, /*bin=*/bytes,
                               /*ext=*/0, /*depth=*/16);
}

struct Leaf {
  std::string key;   // as sent (for messages)
  std::string path;  // normalized: '.' → '/', nested maps joined with '/'
  const msgpack::object* value;
};

void flatten(const msgpack::object& map, const std::string& prefix_key,
             const std::string& prefix_path, std::vector<Leaf>& out) {
  for (std::uint32_t i = 0; i < map.via.map.size; ++i) {
    const msgpack::object_kv& kv = map.via.map.ptr[i];
    const auto key_bytes = as_bytes(kv.key);
    if (!key_bytes) throw_invalid_argument("observation keys must be strings");
    std::string key(*key_bytes);
    std::string path = key;
    std::replace(path.begin(), path.end(), '.', '/');
    const std::string full_key = prefix_key.empty() ? key : prefix_key + "/" + key;
    const std::string full_path = prefix_path.empty() ? path : prefix_path + "/" + path;
    // ndarray / npgeneric maps are values, other maps are namespaces.
    if (kv.val.type == msgpack::type::MAP && !is_ndarray(kv.val) && !is_npgeneric(kv.val)) {
      flatten(kv.val, full_key, full_path, out);
    } else {
      out.push_back({full_key, full_path, &kv.val});
    }
  }
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::uint64_t to_uint(const msgpack::object& o, const std::string& key) {
  const auto v = scalar_from_msgpack(o);
  if (!v || *v < 0 || *v != static_cast<double>(static_cast<std::uint64_t>(*v))) {
    throw_invalid_argument("'" + key + "' must be a non-negative integer");
  }
  return static_cast<std::uint64_t>(*v);
}

}  // namespace

DecodedPolicyRequest decode_policy_request(std::string_view bytes,
                                           const runtime::ActionSourceInfo& info) {
  msgpack::object_handle handle;
  std::size_t offset = 0;
  try {
    handle = msgpack::unpack(bytes.data(), bytes.size(), offset, nullptr, nullptr,
                             request_limits(bytes.size()));
  } catch (const msgpack::insufficient_bytes&) {
    throw_invalid_argument("malformed msgpack: the message is truncated");
  } catch (const msgpack::depth_size_overflow&) {
    throw_invalid_argument("malformed msgpack: nested too deeply");
  } catch (const msgpack::size_overflow&) {
    throw_invalid_argument("malformed msgpack: a map, array or string exceeds the size limits");
  } catch (const std::exception&) {
    throw_invalid_argument("malformed msgpack: not a valid msgpack message");
  }
  if (offset != bytes.size()) {
    throw_invalid_argument("malformed msgpack: " + std::to_string(bytes.size() - offset) +
                           " trailing bytes after the message");
  }
  const msgpack::object& root = handle.get();
  if (root.type != msgpack::type::MAP) {
    throw_invalid_argument("the request must be a msgpack map of observations");
  }
  std::vector<Leaf> leaves;
  flatten(root, "", "", leaves);

  DecodedPolicyRequest out;
  Observation& obs = out.request.observation;
  bool have_state = false, have_instruction = false, have_seed = false;
  const auto duplicate = [](const std::string& key, const std::string& what) {
    throw_invalid_argument("'" + key + "' gives the " + what + " a second time");
  };
  for (const Leaf& leaf : leaves) {
    std::string_view rest = leaf.path;
    if (rest.starts_with("observation/"))
      rest.remove_prefix(std::string_view("observation/").size());
    std::string camera;
    if (rest == "image") {
      if (info.cameras.empty())
        throw_invalid_argument("'" + leaf.key + "': this policy reads no camera");
      camera = info.cameras.front();
    } else if (rest.starts_with("images/")) {
      camera = std::string(rest.substr(7));
    } else if (rest.ends_with("_image") && rest.size() > 6 &&
               rest.find('/') == std::string_view::npos) {
      camera = std::string(rest.substr(0, rest.size() - 6));
    }
    if (!camera.empty() || rest.starts_with("images/")) {
      if (std::find(info.cameras.begin(), info.cameras.end(), camera) == info.cameras.end()) {
        throw_invalid_argument("'" + leaf.key + "': camera '" + camera +
                               "' is not read by this policy (it reads: " + join(info.cameras) +
                               ")");
      }
      if (obs.images.count(camera)) duplicate(leaf.key, "image of camera '" + camera + "'");
      obs.images[camera] = ndarray_to_image(ndarray_from_msgpack(*leaf.value, leaf.key), leaf.key);
    } else if (rest == "state") {
      if (have_state) duplicate(leaf.key, "state");
      const NdArray a = ndarray_from_msgpack(*leaf.value, leaf.key);
      if (a.shape.size() != 1) {
        throw_invalid_argument("'" + leaf.key + "': state must be 1-D, got " +
                               std::to_string(a.shape.size()) + "-D");
      }
      obs.state = ndarray_to_doubles(a, leaf.key);
      for (std::size_t i = 0; i < obs.state.size(); ++i) {
        if (!std::isfinite(obs.state[i])) {
          throw_invalid_argument("'" + leaf.key + "': element " + std::to_string(i) +
                                 " is not a finite number");
        }
      }
      check_state_size(obs.state, info, leaf.key);
      have_state = true;
    } else if (rest == "prompt" || rest == "instruction" || rest == "task") {
      if (have_instruction) duplicate(leaf.key, "instruction");
      if (leaf.value->type != msgpack::type::STR) {
        throw_invalid_argument("'" + leaf.key + "' must be a string");
      }
      obs.instruction.assign(leaf.value->via.str.ptr, leaf.value->via.str.size);
      runtime::validate_instruction(obs.instruction);
      have_instruction = true;
    } else if (leaf.path == "sequence") {
      out.request.sequence = to_uint(*leaf.value, leaf.key);
      out.has_sequence = true;
    } else if (leaf.path == "seed") {
      if (have_seed) duplicate(leaf.key, "seed");
      out.request.seed = to_uint(*leaf.value, leaf.key);
      have_seed = true;
    } else {
      throw_invalid_argument(
          "unknown observation key '" + leaf.key +
          "' (accepted: [observation/]images/NAME, image, NAME_image, state, prompt, "
          "instruction, sequence, seed)");
    }
  }
  return out;
}

std::string non_finite_action(const runtime::ActionReply& reply, bool as_float32) {
  for (std::size_t i = 0; i < reply.actions.size(); ++i) {
    for (std::size_t k = 0; k < reply.actions[i].size(); ++k) {
      const double x = reply.actions[i][k];
      if (std::isfinite(x) && (!as_float32 || std::isfinite(static_cast<float>(x)))) continue;
      const std::string value = std::isnan(x)       ? "NaN"
                                : !std::isfinite(x) ? (x > 0 ? "Inf" : "-Inf")
                                                    : std::to_string(x) + ", beyond float32";
      return "the policy produced a non-finite action (actions[" + std::to_string(i) + "][" +
             std::to_string(k) + "] is " + value +
             "); the server refuses to send it: its checkpoint's weights or normalization "
             "statistics are broken";
    }
  }
  return "";
}

std::string encode_policy_reply(const runtime::ActionReply& reply, const ServerTiming& timing) {
  if (std::string bad = non_finite_action(reply, /*as_float32=*/true); !bad.empty()) {
    throw Error(ErrorCategory::kInternal, bad);
  }
  std::vector<std::vector<float>> rows;
  rows.reserve(reply.actions.size());
  for (const auto& row : reply.actions) rows.emplace_back(row.begin(), row.end());
  msgpack::sbuffer buffer;
  msgpack::packer<msgpack::sbuffer> pk(buffer);
  const bool command = !reply.command_text.empty();
  pk.pack_map(command ? 5 : 4);
  pk.pack(std::string("actions"));
  pack_ndarray(pk, float32_matrix(rows));
  pk.pack(std::string("sequence"));
  pk.pack(reply.sequence);
  pk.pack(std::string("dt_s"));
  pk.pack(reply.dt_s);
  pk.pack(std::string("server_timing"));
  pk.pack_map(timing.prev_total_ms >= 0 ? 3 : 2);
  pk.pack(std::string("infer_ms"));
  pk.pack(timing.infer_ms);
  pk.pack(std::string("decode_ms"));
  pk.pack(timing.decode_ms);
  if (timing.prev_total_ms >= 0) {
    pk.pack(std::string("prev_total_ms"));
    pk.pack(timing.prev_total_ms);
  }
  if (command) {
    pk.pack(std::string("command"));
    pk.pack(reply.command_text);
  }
  return std::string(buffer.data(), buffer.size());
}

nlohmann::json policy_metadata(const runtime::ActionSourceInfo& info) {
  return {{"server", "libvla"},
          {"protocol", "openpi-msgpack-numpy"},
          {"head", info.head},
          {"action_horizon", info.horizon},
          {"action_dim", info.action_dim},
          {"dt_s", info.dt_s},
          {"cameras", info.cameras},
          {"image_size", {info.image_height, info.image_width}},
          {"state_dim", info.state_dim},
          {"json_commands", info.json_commands},
          {"parameters", info.parameters},
          {"recipe", info.recipe},
          {"readme", info.readme}};
}

std::string encode_metadata(const nlohmann::json& metadata) {
  const std::vector<std::uint8_t> bytes = nlohmann::json::to_msgpack(metadata);
  return std::string(bytes.begin(), bytes.end());
}

void check_state_size(const std::vector<double>& state, const runtime::ActionSourceInfo& info,
                      std::string_view what) {
  if (state.empty() || static_cast<int>(state.size()) == info.state_dim) return;
  if (info.state_dim == 0) {
    throw_invalid_argument("'" + std::string(what) + "': this policy reads no state (got " +
                           std::to_string(state.size()) + " values)");
  }
  throw_invalid_argument("'" + std::string(what) + "' has " + std::to_string(state.size()) +
                         " values; this policy reads " + std::to_string(info.state_dim));
}

std::string error_frame(std::string_view message) {
  return "error: " + std::string(message);
}

}  // namespace vla::serve
