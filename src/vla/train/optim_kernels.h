// The optimizer's per-value arithmetic as plain loops over raw float buffers (torch-free): one
// AdamW update reads each parameter, gradient and moment once, where the eager update ran ~8
// tensor ops per parameter (each a dispatcher call, a temporary and a pass over memory); the
// gradient norm and its clipping are one pass each. adamw.cpp calls them for float CPU
// contiguous tensors and keeps its tensor ops for everything else.
//
// Contract: the same update as the eager AdamW (adamw.h) within float rounding —
// tests/train/optim_kernels_test.cpp compares both.
#pragma once

#include <cstdint>

namespace vla::train {

struct AdamWStep {
  float lr = 0, beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f;
  // 1 − β computed in double, then rounded (1.0f − 0.999f is off by 1.3e-5 relative).
  float one_minus_beta1 = 0.1f, one_minus_beta2 = 0.001f;
  float decay = 1;         // p ← p·decay first (1 − lr·weight_decay, or 1 for no decay)
  float inv_sqrt_bc2 = 1;  // 1 / sqrt(1 − β2^t)
  float step_size = 0;     // lr / (1 − β1^t)
};

// p ← p·decay; m ← β1 m + (1 − β1) g; v ← β2 v + (1 − β2) g²;
// p ← p − step_size · m / (sqrt(v)·inv_sqrt_bc2 + eps), for n values.
void adamw_update(float* p, const float* g, float* m, float* v, std::int64_t n, const AdamWStep& s);

// Σ g² over n values, accumulated in double.
double sum_squares(const float* g, std::int64_t n);

// g ← g · scale for n values.
void scale_values(float* g, std::int64_t n, float scale);

}  // namespace vla::train
