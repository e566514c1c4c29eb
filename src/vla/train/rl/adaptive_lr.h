// The KL-adaptive learning rate common in legged-robot PPO: after measuring how far a step
// would start from the rollout's policy (mean KL over the minibatch), shrink the rate when the
// policy has moved more than twice the target and grow it when it moved less than half of it.
// Factor 1.5 and the [lr_min, lr_max] bounds keep it from running away on one noisy estimate.
#pragma once

#include <algorithm>

namespace vla::train::rl {

inline constexpr double kAdaptiveLrFactor = 1.5;

inline double adapt_lr(double lr, double kl, double desired_kl, double lr_min, double lr_max) {
  if (kl > 2.0 * desired_kl) {
    lr /= kAdaptiveLrFactor;
  } else if (kl < 0.5 * desired_kl) {
    lr *= kAdaptiveLrFactor;
  }
  return std::clamp(lr, lr_min, lr_max);
}

}  // namespace vla::train::rl
