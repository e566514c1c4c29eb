#include "vla/nn/blas.h"

#include <climits>

#include "vla/core/error.h"

// Fortran BLAS, column-major; every BLAS (OpenBLAS, reference) exports it.
extern "C" void sgemm_(const char* transa, const char* transb, const int* m, const int* n,
                       const int* k, const float* alpha, const float* a, const int* lda,
                       const float* b, const int* ldb, const float* beta, float* c, const int* ldc);

namespace vla::nn {
namespace {
int to_int(std::int64_t v) {
  if (v < 0 || v > INT_MAX) throw_invalid_argument("gemm_rm: dimension out of BLAS int range");
  return static_cast<int>(v);
}
}  // namespace

void gemm_rm(bool trans_b, std::int64_t m, std::int64_t n, std::int64_t k, float alpha,
             const float* a, std::int64_t lda, const float* b, std::int64_t ldb, float beta,
             float* c, std::int64_t ldc) {
  gemm_rm_t(false, trans_b, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

void gemm_rm_t(bool trans_a, bool trans_b, std::int64_t m, std::int64_t n, std::int64_t k,
               float alpha, const float* a, std::int64_t lda, const float* b, std::int64_t ldb,
               float beta, float* c, std::int64_t ldc) {
  if (m == 0 || n == 0) return;
  if (k == 0) {  // BLAS would scale C by beta; do it here so every BLAS behaves the same
    for (std::int64_t i = 0; i < m; ++i)
      for (std::int64_t j = 0; j < n; ++j)
        c[i * ldc + j] = beta == 0.0f ? 0.0f : beta * c[i * ldc + j];
    return;
  }
  // Row-major C = A·op(B) is column-major Cᵀ = op(B)ᵀ·Aᵀ, and a row-major matrix read
  // column-major is its transpose: so B goes first, transposed when trans_b (A when trans_a).
  const int im = to_int(n), in = to_int(m), ik = to_int(k);
  const int ilda = to_int(ldb), ildb = to_int(lda), ildc = to_int(ldc);
  const char ta = trans_b ? 'T' : 'N', tb = trans_a ? 'T' : 'N';
  sgemm_(&ta, &tb, &im, &in, &ik, &alpha, b, &ilda, a, &ildb, &beta, c, &ildc);
}

}  // namespace vla::nn
