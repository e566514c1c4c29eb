// ActionSource: whatever produces actions from an observation — a local Policy (policy_source.h),
// later a remote policy server. The executor and the server only talk to this interface, so
// they never include torch.
//
// Contract: info() is constant for the source's lifetime. infer() is thread-safe (several
// threads may call it at once), deterministic for a given (observation, seed), and throws
// vla::Error (kInvalidArgument) naming what is wrong in the observation (a missing camera, a
// wrong image size or state length, a bad instruction) before doing any expensive work.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "vla/core/observation.h"

namespace vla::runtime {

// An encoded prefix a source may hand back for reuse (latent-action caching): opaque to the
// caller, read only by the source that made it (policy_source.cpp's holds the latent actions).
struct LatentHandle {
  virtual ~LatentHandle() = default;
};

struct ActionRequest {
  Observation observation;
  std::uint64_t sequence = 0;  // echoed in the reply; the scheduler discards replies older
                               // than the newest one it executes
  std::uint64_t seed = 0;      // sampling seed of this call (same seed, same actions)
  // Think before acting (policy/thinking.h): with `think` the source answers the instruction
  // and acts on instruction + answer, or, when `thought` is not empty, on instruction + that
  // cached answer (the caller decides how often reasoning re-runs). Sources that cannot think
  // ignore both and reply with no thought.
  bool think = false;
  std::string thought;
  // Latent-action caching (InstructVLA's dual-frequency inference, policy/thinking.h): with
  // `cache_latent` a source that can returns the prefix it encoded (ActionReply::latent); a
  // request carrying that `latent` back acts on it, so only the action expert runs (the
  // actions then see no new image or state). The caller decides how long a handle is reused.
  // Sources that cannot cache ignore both and reply with no handle.
  bool cache_latent = false;
  std::shared_ptr<const LatentHandle> latent;
};

struct ActionReply {
  std::uint64_t sequence = 0;
  std::vector<std::vector<double>> actions;  // [H][D] robot units (SI, radians), unnormalized
  double dt_s = 0.1;                         // spacing of consecutive rows, seconds
  std::string command_text;    // JSON-command policies: the seed-001 command (actions then hold
                               // the command's (distance m, signed angle rad) signature)
  double latency_s = 0.0;      // wall time infer() took
  std::string thought;         // the answer the actions read (think requests; else "")
  bool thought_fresh = false;  // written by this call rather than taken from the request
  std::shared_ptr<const LatentHandle> latent;  // cache_latent requests: the prefix acted on
  bool latent_fresh = false;  // encoded by this call rather than taken from the request
};

struct ActionSourceInfo {
  std::string head;  // "flow" | "diffusion" | "token" | "json" | ...
  int horizon = 0;   // H
  int action_dim = 0;
  double dt_s = 0.1;
  std::vector<std::string> cameras;       // Observation::images keys the source needs
  int image_width = 0, image_height = 0;  // what it resizes to (any size is accepted)
  int state_dim = 0;                      // 0 = no proprioception input
  bool json_commands = false;             // replies carry command_text
  // For a model card (vla serve's /v1/info); empty / 0 where the source does not know.
  std::int64_t parameters = 0;  // the model's parameter count
  std::string recipe;           // the training run's config.yaml (RUN/checkpoints/step_N/../..)
  std::string readme;           // the checkpoint folder's README.md
};

class ActionSource {
 public:
  virtual ~ActionSource() = default;
  virtual ActionSourceInfo info() const = 0;
  virtual ActionReply infer(const ActionRequest& request) = 0;
};

// The instruction rules every entry point shares (session, /v1/act, policy source): non-empty,
// at most kMaxInstructionBytes bytes, valid UTF-8, no NUL. Throws vla::Error
// (kInvalidArgument) saying which rule failed.
inline constexpr std::size_t kMaxInstructionBytes = 512;
void validate_instruction(std::string_view instruction);

}  // namespace vla::runtime
