#include "vla/nn/fast_math.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

// The loops are templates over a vector width W (GCC/Clang vector extensions), instantiated once
// per instruction set inside a function compiled for it (`target` attribute): W = 16 floats for
// AVX-512, 8 for AVX2+FMA, 4 for baseline SSE2, so every vector is one native register. The table
// is picked once from the CPU (kernels()); the project's compile flags stay baseline x86-64.
// Explicit vectors rather than auto-vectorization because GCC at -O2 (the "very cheap" cost
// model) leaves loops with a remainder or a select scalar, and rather than one 16-wide type for
// all because GCC scalarizes parts of a vector wider than the target's registers.
#define VLA_INLINE inline __attribute__((always_inline))
// Vectors are passed only to always_inline helpers, so the ABI note about passing them by value
// (which differs between instruction sets) does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace vla::nn::fast {
namespace {

// Reductions accumulate in kBlock lanes whatever W is (kBlock / W vectors), so their summation
// order, hence their result, is the same on every instruction set.
constexpr std::int64_t kBlock = 16;

template <int W>
struct Vec {
  typedef float F __attribute__((vector_size(W * sizeof(float))));
  typedef std::int32_t I __attribute__((vector_size(W * sizeof(std::int32_t))));
};

template <int W>
VLA_INLINE typename Vec<W>::F splat(float v) {
  return typename Vec<W>::F{} + v;
}
template <int W>
VLA_INLINE typename Vec<W>::F load(const float* p) {
  typename Vec<W>::F v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
// The first n (< W) values of p, the other lanes `fill`.
template <int W>
VLA_INLINE typename Vec<W>::F load_part(const float* p, std::int64_t n, float fill) {
  typename Vec<W>::F v = splat<W>(fill);
  for (std::int64_t j = 0; j < n; ++j) v[j] = p[j];
  return v;
}
template <int W>
VLA_INLINE void store(float* p, const typename Vec<W>::F& v) {
  std::memcpy(p, &v, sizeof v);
}
template <int W>
VLA_INLINE void store_part(float* p, const typename Vec<W>::F& v, std::int64_t n) {
  for (std::int64_t j = 0; j < n; ++j) p[j] = v[j];
}

constexpr float kExpLo = -87.3365f;  // below: the result would be denormal; flushed to 0
constexpr float kExpHi = 88.7228f;   // above: past FLT_MAX

// exp(x) = 2ⁿ · exp(r), n = round(x / ln 2), |r| ≤ ln 2 / 2: r by a two-part ln 2 (n · kLn2Hi
// is exact), exp(r) by its degree-7 Taylor polynomial (truncation < 1e-8 relative, under half
// an ulp), 2ⁿ built in the exponent bits. Only arithmetic and lane selects: no branches.
template <int W>
VLA_INLINE typename Vec<W>::F exp_vec(const typename Vec<W>::F& x) {
  using F = typename Vec<W>::F;
  using I = typename Vec<W>::I;
  constexpr float kLog2e = 1.44269504088896341f;
  constexpr float kLn2Hi = 0.693359375f;  // 8 significant bits
  constexpr float kLn2Lo = -2.12194440e-4f;
  constexpr float kRound = 12582912.0f;  // 1.5·2²³: adding it rounds to an integer
  const F lo = splat<W>(kExpLo), hi = splat<W>(kExpHi);
  F xc = x < lo ? lo : x;  // NaN passes through both selects
  xc = xc > hi ? hi : xc;
  const F t = xc * kLog2e + kRound;
  const F n = t - kRound;
  const I ni = reinterpret_cast<I>(t) - std::bit_cast<std::int32_t>(kRound);
  const F r = (xc - n * kLn2Hi) - n * kLn2Lo;
  F p = splat<W>(1.0f / 5040.0f);
  p = p * r + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  // n ∈ [-126, 128]; 2¹²⁸ is not a float, so scale by 2^min(n, 127) and once more by 2.
  const I cap = I{} + 127;
  const I e = ni < cap ? ni : cap;
  const F scale = reinterpret_cast<F>((e + 127) << 23);
  F y = p * scale * (ni > cap ? splat<W>(2.0f) : splat<W>(1.0f));
  y = x < lo ? splat<W>(0.0f) : y;
  y = x > hi ? splat<W>(std::numeric_limits<float>::infinity()) : y;
  return x != x ? x : y;  // NaN in, NaN out
}

// g / (1 + exp(-g)) is -0 (not NaN) when exp overflows.
template <int W>
VLA_INLINE typename Vec<W>::F silu_mul_vec(const typename Vec<W>::F& g,
                                           const typename Vec<W>::F& u) {
  return g / (1.0f + exp_vec<W>(-g)) * u;
}

// 0.5·(1 + tanh(u)) = sigmoid(2u): one exp and no cancellation near u = 0.
template <int W>
VLA_INLINE typename Vec<W>::F gelu_tanh_vec(const typename Vec<W>::F& x) {
  constexpr float kTwoBeta = 2.0f * 0.7978845608028654f;  // 2·√(2/π)
  constexpr float kKappa = 0.044715f;
  const typename Vec<W>::F u2 = kTwoBeta * (x + kKappa * x * x * x);
  return x / (1.0f + exp_vec<W>(-u2));
}

// Applies f to n values W at a time, the tail through a padded vector.
template <int W, class Fn>
VLA_INLINE void map(const float* x, std::int64_t n, float* out, Fn f) {
  std::int64_t i = 0;
  for (; i + W <= n; i += W) store<W>(out + i, f(load<W>(x + i)));
  if (i < n) store_part<W>(out + i, f(load_part<W>(x + i, n - i, 0.0f)), n - i);
}

// Σ f(x[i]) with kBlock lanes; `pad` is a value with f(pad) = 0 for the tail.
template <int W, class Fn>
VLA_INLINE float reduce_sum(const float* x, std::int64_t n, float pad, Fn f) {
  using F = typename Vec<W>::F;
  constexpr int kVecs = kBlock / W;
  F acc[kVecs] = {};
  std::int64_t i = 0;
  for (; i + kBlock <= n; i += kBlock)
    for (int k = 0; k < kVecs; ++k) acc[k] += f(load<W>(x + i + k * W));
  for (int k = 0; k < kVecs && i < n; ++k, i += W)
    acc[k] += f(i + W <= n ? load<W>(x + i) : load_part<W>(x + i, n - i, pad));
  float s = 0.0f;  // lane 0 + lane 1 + … of the kBlock lanes, in this order
  for (int k = 0; k < kVecs; ++k)
    for (int j = 0; j < W; ++j) s += acc[k][j];
  return s;
}

template <int W>
VLA_INLINE float reduce_max(const float* x, std::int64_t n) {
  using F = typename Vec<W>::F;
  constexpr float kNegInf = -std::numeric_limits<float>::infinity();
  F m = splat<W>(kNegInf);
  std::int64_t i = 0;
  for (; i + W <= n; i += W) {
    const F v = load<W>(x + i);
    m = v > m ? v : m;
  }
  if (i < n) {
    const F v = load_part<W>(x + i, n - i, kNegInf);
    m = v > m ? v : m;
  }
  float mx = m[0];
  for (int j = 1; j < W; ++j) mx = m[j] > mx ? m[j] : mx;
  return mx;  // the maximum is exact, so the lane order does not matter
}

template <int W>
VLA_INLINE void exp_loop(const float* x, std::int64_t n, float* out) {
  map<W>(
      x, n, out, [](const auto& v) __attribute__((always_inline)) { return exp_vec<W>(v); });
}

template <int W>
VLA_INLINE void softmax_loop(float* row, std::int64_t n) {
  if (n <= 0) return;
  using F = typename Vec<W>::F;
  constexpr int kVecs = kBlock / W;
  const float mx = reduce_max<W>(row, n);
  // exp and its sum in one pass, accumulated exactly as reduce_sum does (kBlock lanes), so the
  // result is the same as exp-then-sum; the tail's missing lanes add 0.
  F acc[kVecs] = {};
  std::int64_t i = 0;
  for (; i + kBlock <= n; i += kBlock) {
    for (int k = 0; k < kVecs; ++k) {
      const F e = exp_vec<W>(load<W>(row + i + k * W) - mx);
      store<W>(row + i + k * W, e);
      acc[k] += e;
    }
  }
  for (int k = 0; k < kVecs && i < n; ++k, i += W) {
    if (i + W <= n) {
      const F e = exp_vec<W>(load<W>(row + i) - mx);
      store<W>(row + i, e);
      acc[k] += e;
    } else {
      store_part<W>(row + i, exp_vec<W>(load_part<W>(row + i, n - i, 0.0f) - mx), n - i);
      acc[k] += load_part<W>(row + i, n - i, 0.0f);
    }
  }
  float sum = 0.0f;  // lane 0 + lane 1 + … of the kBlock lanes, in reduce_sum's order
  for (int k = 0; k < kVecs; ++k)
    for (int j = 0; j < W; ++j) sum += acc[k][j];
  const float inv = 1.0f / sum;
  map<W>(
      row, n, row, [inv](const auto& v) __attribute__((always_inline)) { return v * inv; });
}

template <int W>
VLA_INLINE void silu_mul_loop(const float* gate, const float* up, std::int64_t n, float* out) {
  std::int64_t i = 0;
  for (; i + W <= n; i += W) store<W>(out + i, silu_mul_vec<W>(load<W>(gate + i), load<W>(up + i)));
  if (i < n) {
    store_part<W>(
        out + i,
        silu_mul_vec<W>(load_part<W>(gate + i, n - i, 0.0f), load_part<W>(up + i, n - i, 0.0f)),
        n - i);
  }
}

template <int W>
VLA_INLINE void gelu_tanh_loop(float* x, std::int64_t n) {
  map<W>(
      x, n, x, [](const auto& v) __attribute__((always_inline)) { return gelu_tanh_vec<W>(v); });
}

template <int W>
VLA_INLINE void layer_norm_loop(const float* x, std::int64_t rows, std::int64_t dim,
                                const float* weight, const float* bias, float eps, float* out) {
  using F = typename Vec<W>::F;
  const float inv_dim = 1.0f / static_cast<float>(dim);
  for (std::int64_t r = 0; r < rows; ++r) {
    const float* xr = x + r * dim;
    float* o = out + r * dim;
    const float mean =
        reduce_sum<W>(
            xr, dim, 0.0f, [](const F& v) __attribute__((always_inline)) { return v; }) *
        inv_dim;
    const float var = reduce_sum<W>(
                          xr, dim, mean,
                          [mean](const F& v) __attribute__((always_inline)) {
                            const F d = v - mean;
                            return d * d;
                          }) *
                      inv_dim;
    const float rstd = 1.0f / std::sqrt(var + eps);
    std::int64_t i = 0;
    if (weight != nullptr && bias != nullptr) {
      for (; i + W <= dim; i += W)
        store<W>(o + i, (load<W>(xr + i) - mean) * rstd * load<W>(weight + i) + load<W>(bias + i));
    }
    for (; i < dim; ++i) {
      const float v = (xr[i] - mean) * rstd;
      o[i] = (weight != nullptr ? v * weight[i] : v) + (bias != nullptr ? bias[i] : 0.0f);
    }
  }
}

template <int W>
VLA_INLINE void rms_norm_loop(const float* x, std::int64_t rows, std::int64_t dim,
                              const float* weight, float eps, float* out) {
  using F = typename Vec<W>::F;
  for (std::int64_t r = 0; r < rows; ++r) {
    const float* xr = x + r * dim;
    float* o = out + r * dim;
    const float ss = reduce_sum<W>(
        xr, dim, 0.0f, [](const F& v) __attribute__((always_inline)) { return v * v; });
    const float inv = 1.0f / std::sqrt(ss / static_cast<float>(dim) + eps);
    std::int64_t i = 0;
    for (; i + W <= dim; i += W) store<W>(o + i, load<W>(xr + i) * inv * load<W>(weight + i));
    for (; i < dim; ++i) o[i] = xr[i] * inv * weight[i];
  }
}

// One table of entry points per instruction set: each function is compiled for TARGET with
// vectors of W floats.
#define VLA_FAST_KERNELS(NAME, TARGET, W)                                                          \
  TARGET void NAME##_exp(const float* x, std::int64_t n, float* out) {                             \
    exp_loop<W>(x, n, out);                                                                        \
  }                                                                                                \
  TARGET void NAME##_softmax(float* row, std::int64_t n) {                                         \
    softmax_loop<W>(row, n);                                                                       \
  }                                                                                                \
  TARGET void NAME##_silu_mul(const float* g, const float* u, std::int64_t n, float* out) {        \
    silu_mul_loop<W>(g, u, n, out);                                                                \
  }                                                                                                \
  TARGET void NAME##_gelu_tanh(float* x, std::int64_t n) {                                         \
    gelu_tanh_loop<W>(x, n);                                                                       \
  }                                                                                                \
  TARGET void NAME##_layer_norm(const float* x, std::int64_t rows, std::int64_t dim,               \
                                const float* w, const float* b, float eps, float* out) {           \
    layer_norm_loop<W>(x, rows, dim, w, b, eps, out);                                              \
  }                                                                                                \
  TARGET void NAME##_rms_norm(const float* x, std::int64_t rows, std::int64_t dim, const float* w, \
                              float eps, float* out) {                                             \
    rms_norm_loop<W>(x, rows, dim, w, eps, out);                                                   \
  }                                                                                                \
  constexpr Kernels NAME##_kernels{#NAME,           NAME##_exp,       NAME##_softmax,              \
                                   NAME##_silu_mul, NAME##_gelu_tanh, NAME##_layer_norm,           \
                                   NAME##_rms_norm};

#if defined(__GNUC__) && defined(__x86_64__)
#define VLA_FAST_X86 1
VLA_FAST_KERNELS(avx512f, __attribute__((target("arch=x86-64-v4"))), 16)
VLA_FAST_KERNELS(avx2, __attribute__((target("arch=x86-64-v3"))), 8)
#else
#define VLA_FAST_X86 0
#endif
VLA_FAST_KERNELS(baseline, , 4)

const Kernels* pick() {
#if VLA_FAST_X86
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4")) return &avx512f_kernels;
  if (__builtin_cpu_supports("x86-64-v3")) return &avx2_kernels;
#endif
  return &baseline_kernels;
}

}  // namespace

const Kernels& kernels() {
  static const Kernels* const best = pick();
  return *best;
}

const Kernels* kernels_for(std::string_view isa) {
#if VLA_FAST_X86
  __builtin_cpu_init();
  if (isa == "avx512f") return __builtin_cpu_supports("x86-64-v4") ? &avx512f_kernels : nullptr;
  if (isa == "avx2") return __builtin_cpu_supports("x86-64-v3") ? &avx2_kernels : nullptr;
#endif
  if (isa == "baseline") return &baseline_kernels;
  return nullptr;
}

float exp(float x) {
  float v = x;
  kernels().exp(&v, 1, &v);
  return v;
}

void exp(const float* x, std::int64_t n, float* out) {
  kernels().exp(x, n, out);
}
void softmax_row(float* row, std::int64_t n) {
  kernels().softmax_row(row, n);
}
void silu_mul(const float* gate, const float* up, std::int64_t n, float* out) {
  kernels().silu_mul(gate, up, n, out);
}
void gelu_tanh(float* x, std::int64_t n) {
  kernels().gelu_tanh(x, n);
}
void layer_norm_rows(const float* x, std::int64_t rows, std::int64_t dim, const float* weight,
                     const float* bias, float eps, float* out) {
  kernels().layer_norm_rows(x, rows, dim, weight, bias, eps, out);
}
void rms_norm_rows(const float* x, std::int64_t rows, std::int64_t dim, const float* weight,
                   float eps, float* out) {
  kernels().rms_norm_rows(x, rows, dim, weight, eps, out);
}
const char* isa() {
  return kernels().isa;
}

}  // namespace vla::nn::fast
