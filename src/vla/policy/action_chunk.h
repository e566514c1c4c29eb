// ActionChunk: H future actions predicted at once (seed 000 §5); the runtime executes them.
#pragma once

#include <torch/torch.h>

namespace vla::policy {

struct ActionChunk {
  torch::Tensor actions;  // [H, D] float32, the robot's action units (SI, radians), unnormalized
  double start_s = 0.0;   // observation time the chunk starts at, seconds
  double dt_s = 0.1;      // spacing of consecutive actions, seconds
  std::int64_t horizon() const { return actions.defined() ? actions.size(0) : 0; }
};

}  // namespace vla::policy
