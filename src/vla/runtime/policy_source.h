// A libvla Policy as an ActionSource. Torch-free header (the Policy is only forward-declared):
// the server and the executor include it without compiling torch; policy_source.cpp is the
// module's only torch translation unit.
//
// Each infer() makes a fresh EpisodeState from the request's seed, so replies depend only on
// (observation, seed, and the cached thought / latent handle the request carries) and calls
// from several threads never share state: a latent handle is immutable once made. The observation
// is validated before any tensor is built: every camera the policy reads present and RGB with sides
// in [8, 4096], state of the policy's length with finite values, instruction per
// validate_instruction(). Violations throw vla::Error (kInvalidArgument) naming the field.
#pragma once

#include <filesystem>
#include <memory>

#include "vla/runtime/action_source.h"

namespace vla::policy {
class Policy;
}

namespace vla::runtime {

// Throws vla::Error (invalid argument) when `policy` is null or still in training mode.
// `dir`, when given, is the checkpoint folder the policy came from: its README.md and the run's
// config.yaml (a checkpoint of `vla train` sits in RUN/checkpoints/step_N) go into the info.
std::shared_ptr<ActionSource> make_policy_source(std::shared_ptr<const policy::Policy> policy,
                                                 const std::filesystem::path& dir = {});
// The checkpoint at `dir` by its family (policy::detect_family): a libvla policy is
// Policy::load(dir) + make_policy_source; a SmolVLA or Qwen2-VL checkpoint is
// load_family_source (family_source.h) with `tokenizer` (empty: DIR/tokenizer.json) and
// `kernels` (FamilySourceOptions::kernels; a libvla policy takes only "off", its own kernels
// being always on).
std::shared_ptr<ActionSource> load_policy_source(const std::filesystem::path& dir,
                                                 const std::filesystem::path& tokenizer = {},
                                                 const std::string& kernels = "off");

}  // namespace vla::runtime
