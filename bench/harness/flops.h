// FLOP counts of a policy's forward passes, from its config's shapes (a multiply-add counts 2).
// Only matrix products are counted (linear layers, the patch convolution, attention scores and
// weighted values); norms, activations and softmax are a few percent at these widths and are
// left out, so achieved GFLOP/s computed from these counts is slightly conservative.
#pragma once

#include <cstdint>

#include "vla/policy/policy_config.h"

namespace vla::bench {

struct FlopCount {
  double vision = 0;       // ViT (or 0 for ResNet: not counted) + projector, all cameras
  double backbone = 0;     // the Llama prefill over `prefix_tokens`
  double expert_step = 0;  // one action-expert forward (flow / diffusion) over H tokens
  double prefill() const { return vision + backbone; }
};

// `prefix_tokens`: P = camera tokens + state token + instruction tokens.
FlopCount flop_count(const policy::PolicyConfig& config, std::int64_t prefix_tokens);

}  // namespace vla::bench
