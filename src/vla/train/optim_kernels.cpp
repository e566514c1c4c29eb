#include "vla/train/optim_kernels.h"

#include <cmath>

namespace vla::train {

void adamw_update(float* p, const float* g, float* m, float* v, std::int64_t n,
                  const AdamWStep& s) {
  const float b1 = s.beta1, b2 = s.beta2, c1 = s.one_minus_beta1, c2 = s.one_minus_beta2;
  for (std::int64_t i = 0; i < n; ++i) {
    const float gi = g[i];
    const float mi = m[i] * b1 + gi * c1;
    const float vi = v[i] * b2 + gi * gi * c2;
    m[i] = mi;
    v[i] = vi;
    p[i] = p[i] * s.decay - s.step_size * (mi / (std::sqrt(vi) * s.inv_sqrt_bc2 + s.eps));
  }
}

double sum_squares(const float* g, std::int64_t n) {
  // Four partial sums: independent chains the CPU overlaps (the order is fixed per n).
  double a = 0, b = 0, c = 0, d = 0;
  std::int64_t i = 0;
  for (; i + 4 <= n; i += 4) {
    a += static_cast<double>(g[i]) * g[i];
    b += static_cast<double>(g[i + 1]) * g[i + 1];
    c += static_cast<double>(g[i + 2]) * g[i + 2];
    d += static_cast<double>(g[i + 3]) * g[i + 3];
  }
  for (; i < n; ++i) a += static_cast<double>(g[i]) * g[i];
  return (a + b) + (c + d);
}

void scale_values(float* g, std::int64_t n, float scale) {
  for (std::int64_t i = 0; i < n; ++i) g[i] *= scale;
}

}  // namespace vla::train
