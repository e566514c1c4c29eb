#include "vla/nn/packed_gemm.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "vla/core/error.h"
#include "vla/nn/blas.h"

#if defined(__x86_64__)
#include <immintrin.h>
#define VLA_AVX512 __attribute__((target("avx512f,fma")))
#endif

namespace vla::nn {
namespace {

constexpr std::int64_t kPanel = PackedB::kPanel;
constexpr int kMaxRows = 12;  // 12 × 2 accumulators + 2 panel vectors: 26 of 32 zmm registers

// VLA_PACKED_GEMM=0 in the environment starts the process with the packed kernel off (a
// before/after of whole runs from one binary).
bool enabled_from_env() {
  const char* v = std::getenv("VLA_PACKED_GEMM");
  return v == nullptr || std::strcmp(v, "0") != 0;
}

std::atomic<bool> g_enabled{enabled_from_env()};

float* align64(float* p) {
  const auto v = reinterpret_cast<std::uintptr_t>(p);
  return reinterpret_cast<float*>((v + 63) & ~static_cast<std::uintptr_t>(63));
}

#if defined(__x86_64__)
bool cpu_has_avx512() {
  static const bool has = __builtin_cpu_supports("avx512f");
  return has;
}

// MR rows × 32 columns of C: the K loop keeps all 2·MR accumulators in registers and reads one
// 32-float panel row (two aligned loads) and MR broadcasts of A per step. m0/m1: which of the 16 +
// 16 columns exist (the last panel of an N that is not a multiple of 32).
template <int MR>
VLA_AVX512 void micro(std::int64_t k, const float* a, std::int64_t lda, const float* bp,
                      float alpha, float beta, float* c, std::int64_t ldc, __mmask16 m0,
                      __mmask16 m1) {
  __m512 c0[MR], c1[MR];
#pragma GCC unroll 12
  for (int r = 0; r < MR; ++r) {
    c0[r] = _mm512_setzero_ps();
    c1[r] = _mm512_setzero_ps();
  }
  for (std::int64_t kk = 0; kk < k; ++kk) {
    const __m512 b0 = _mm512_load_ps(bp + kk * kPanel);
    const __m512 b1 = _mm512_load_ps(bp + kk * kPanel + 16);
#pragma GCC unroll 12
    for (int r = 0; r < MR; ++r) {
      const __m512 av = _mm512_set1_ps(a[r * lda + kk]);
      c0[r] = _mm512_fmadd_ps(av, b0, c0[r]);
      c1[r] = _mm512_fmadd_ps(av, b1, c1[r]);
    }
  }
  const __m512 va = _mm512_set1_ps(alpha);
  const __m512 vb = _mm512_set1_ps(beta);
#pragma GCC unroll 12
  for (int r = 0; r < MR; ++r) {
    float* cr = c + r * ldc;
    __m512 x0 = _mm512_mul_ps(c0[r], va), x1 = _mm512_mul_ps(c1[r], va);
    if (beta != 0.0f) {
      x0 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m0, cr), vb, x0);
      x1 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m1, cr + 16), vb, x1);
    }
    _mm512_mask_storeu_ps(cr, m0, x0);
    _mm512_mask_storeu_ps(cr + 16, m1, x1);
  }
}

using Micro = void (*)(std::int64_t, const float*, std::int64_t, const float*, float, float, float*,
                       std::int64_t, __mmask16, __mmask16);

template <int... R>
constexpr std::array<Micro, sizeof...(R)> micro_table(std::integer_sequence<int, R...>) {
  return {&micro<R + 1>...};
}

const std::array<Micro, kMaxRows>& micros() {
  static constexpr auto table = micro_table(std::make_integer_sequence<int, kMaxRows>{});
  return table;
}

void gemm_packed_avx512(std::int64_t m, float alpha, const float* a, std::int64_t lda,
                        const PackedB& b, float beta, float* c, std::int64_t ldc) {
  // Rows split into equal blocks of at most kMaxRows (70 = 6 × 11.7: blocks of 12 and 11),
  // so no block is a tiny remainder.
  const std::int64_t blocks = (m + kMaxRows - 1) / kMaxRows;
  const std::int64_t base = m / blocks, extra = m % blocks;
  const float* panel = b.data();
  for (std::int64_t p = 0; p < b.panels(); ++p, panel += b.k * kPanel) {
    const std::int64_t col = p * kPanel, cols = std::min(kPanel, b.n - col);
    const auto m0 = static_cast<__mmask16>(cols >= 16 ? 0xFFFF : (1u << cols) - 1);
    const auto m1 = static_cast<__mmask16>(cols >= 32   ? 0xFFFF
                                           : cols <= 16 ? 0
                                                        : (1u << (cols - 16)) - 1);
    std::int64_t row = 0;
    for (std::int64_t blk = 0; blk < blocks; ++blk) {
      const std::int64_t rows = base + (blk < extra ? 1 : 0);
      micros()[static_cast<std::size_t>(rows - 1)](b.k, a + row * lda, lda, panel, alpha, beta,
                                                   c + row * ldc + col, ldc, m0, m1);
      row += rows;
    }
  }
}
#else
bool cpu_has_avx512() {
  return false;
}
#endif

}  // namespace

const float* PackedB::data() const {
  return align64(const_cast<float*>(storage.data()));
}
float* PackedB::data() {
  return align64(storage.data());
}

bool packed_gemm_supported() {
  return cpu_has_avx512();
}

bool packed_gemm_enabled() {
  return g_enabled.load(std::memory_order_relaxed) && cpu_has_avx512();
}

void set_packed_gemm_enabled(bool on) {
  g_enabled.store(on, std::memory_order_relaxed);
}

void pack_b(bool trans_b, std::int64_t n, std::int64_t k, const float* b, std::int64_t ldb,
            PackedB& out) {
  if (n < 0 || k < 0) throw_invalid_argument("pack_b: negative dimension");
  out.n = n;
  out.k = k;
  const std::int64_t panels = out.panels();
  const auto need = static_cast<std::size_t>(panels * k * kPanel + 16);  // + 16: alignment slack
  if (out.storage.size() < need) out.storage.resize(need);
  float* dst = out.data();
  for (std::int64_t p = 0; p < panels; ++p, dst += k * kPanel) {
    const std::int64_t col = p * kPanel, cols = std::min(kPanel, n - col);
    if (cols < kPanel) std::fill(dst, dst + k * kPanel, 0.0f);
    if (trans_b) {  // op(B)(kk, col + j) = B[col + j][kk]
      for (std::int64_t j = 0; j < cols; ++j) {
        const float* src = b + (col + j) * ldb;
        for (std::int64_t kk = 0; kk < k; ++kk) dst[kk * kPanel + j] = src[kk];
      }
    } else {  // op(B)(kk, col + j) = B[kk][col + j]
      for (std::int64_t kk = 0; kk < k; ++kk)
        std::memcpy(dst + kk * kPanel, b + kk * ldb + col,
                    sizeof(float) * static_cast<std::size_t>(cols));
    }
  }
}

void gemm_packed(std::int64_t m, float alpha, const float* a, std::int64_t lda, const PackedB& b,
                 float beta, float* c, std::int64_t ldc) {
  if (!cpu_has_avx512()) throw_invalid_argument("gemm_packed: this CPU has no AVX-512F");
  if (m < 0 || lda < b.k || ldc < b.n)
    throw_invalid_argument("gemm_packed: row strides shorter than the rows");
  if (m == 0 || b.n == 0) return;
  if (b.k == 0) {  // as gemm_rm: C = beta · C
    for (std::int64_t i = 0; i < m; ++i)
      for (std::int64_t j = 0; j < b.n; ++j)
        c[i * ldc + j] = beta == 0.0f ? 0.0f : beta * c[i * ldc + j];
    return;
  }
#if defined(__x86_64__)
  gemm_packed_avx512(m, alpha, a, lda, b, beta, c, ldc);
#endif
}

void gemm_small(bool trans_b, std::int64_t m, std::int64_t n, std::int64_t k, float alpha,
                const float* a, std::int64_t lda, const float* b, std::int64_t ldb, float beta,
                float* c, std::int64_t ldc) {
  if (!packed_gemm_enabled() || m == 0 || n == 0 || k == 0) {
    gemm_rm(trans_b, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
    return;
  }
  thread_local PackedB scratch;
  pack_b(trans_b, n, k, b, ldb, scratch);
  gemm_packed(m, alpha, a, lda, scratch, beta, c, ldc);
}

}  // namespace vla::nn
