// Rotary position embedding (RoPE) in the Hugging Face Llama layout: the head dimension is split
// into two halves that rotate together ("rotate_half"), frequencies theta^(-2i/d).
#pragma once

#include <torch/torch.h>

namespace vla::nn {

// x [B, H, T, Dh] (Dh even), positions [B, T] int64 -> x rotated by each token's position.
torch::Tensor apply_rope(const torch::Tensor& x, const torch::Tensor& positions, double theta);

}  // namespace vla::nn
