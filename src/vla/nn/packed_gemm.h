// A single-precision matrix product for the inference kernels' small-M shapes (M = 1..~100 tokens,
// N and K = 32..~1000 channels), with the B operand packed into 32-column panels and an AVX-512
// microkernel (up to 12 rows × 32 columns of accumulators in registers). Torch-free.
//
// Why: OpenBLAS 0.3.21 as Debian ships it runs its Haswell (AVX2) kernels on this project's
// AVX-512 machines, and at M = 70 its products reach only ~50–65 % of its own 1024³ rate (a
// per-call copy of both operands, blocking sized for large matrices). Inference weights are
// constant, so they can be packed once (packed_weights.h) and every later product reads the
// panels directly; activations (A) are read in place.
//
// Contract:
// - C[M, N] = alpha · A[M, K] · op(B) + beta · C, A and C row-major with row strides lda, ldc;
//   beta = 0 overwrites C (NaNs in C do not propagate), beta ≠ 0 reads it.
// - The packed kernels run only where packed_gemm_supported() (x86-64 with AVX-512F); elsewhere,
//   or after set_packed_gemm_enabled(false), gemm_small is gemm_rm (blas.h), so every caller has a
//   fallback with the same results up to float rounding (summation order differs).
// - gemm_packed throws vla::Error (invalid_argument) when the CPU lacks AVX-512 or the shapes
//   disagree; gemm_small never requires the packed kernel.
#pragma once

#include <cstdint>
#include <vector>

namespace vla::nn {

// op(B) [K, N] in panels of kPanel columns: element (k, p·kPanel + j) at data()[(p·K + k)·kPanel +
// j], the last panel zero padded. data() is 64-byte aligned.
// Movable, not copyable: data() is the first 64-byte boundary inside `storage`, which a copy
// would not keep at the same offset.
struct PackedB {
  static constexpr std::int64_t kPanel = 32;
  PackedB() = default;
  PackedB(const PackedB&) = delete;
  PackedB& operator=(const PackedB&) = delete;
  PackedB(PackedB&&) = default;
  PackedB& operator=(PackedB&&) = default;

  std::int64_t n = 0, k = 0;
  std::vector<float> storage;
  const float* data() const;
  float* data();
  std::int64_t panels() const { return (n + kPanel - 1) / kPanel; }
};

// True when this build and CPU run the AVX-512 kernel.
bool packed_gemm_supported();
// supported() and not switched off: what gemm_small and the decoder kernel test.
bool packed_gemm_enabled();
// Process-wide switch (tests, before/after benchmarks): false forces the gemm_rm fallback. It
// starts off when the environment has VLA_PACKED_GEMM=0.
void set_packed_gemm_enabled(bool on);

// Packs op(B): B is [N, K] (row stride ldb) when trans_b, else [K, N]. Reuses out's storage.
void pack_b(bool trans_b, std::int64_t n, std::int64_t k, const float* b, std::int64_t ldb,
            PackedB& out);

// C = alpha · A · op(B) + beta · C with op(B) pre-packed (B.k columns of A are read).
void gemm_packed(std::int64_t m, float alpha, const float* a, std::int64_t lda, const PackedB& b,
                 float beta, float* c, std::int64_t ldc);

// gemm_rm's contract (blas.h); packs B into a thread-local buffer (no allocation once it has
// grown) and runs the packed kernel when enabled, else calls gemm_rm.
void gemm_small(bool trans_b, std::int64_t m, std::int64_t n, std::int64_t k, float alpha,
                const float* a, std::int64_t lda, const float* b, std::int64_t ldb, float beta,
                float* c, std::int64_t ldc);

}  // namespace vla::nn
