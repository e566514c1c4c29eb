// Row-major single-precision matrix product on raw pointers, straight to the BLAS that libtorch
// itself links (OpenBLAS on Debian). The inference kernels (decoder_kernel.h) use it instead of
// at::mm: no dispatcher, no result tensor, no heap allocation per call.
//
// Contract: C[M, N] = alpha · A[M, K] · op(B) + beta · C, every matrix row-major with the given
// row strides (lda, ldb, ldc ≥ the row length); op(B) = Bᵀ for B [N, K] when trans_b, else B
// [K, N]. Zero-sized products leave C as beta · C (beta = 0 clears it).
#pragma once

#include <cstdint>

namespace vla::nn {

void gemm_rm(bool trans_b, std::int64_t m, std::int64_t n, std::int64_t k, float alpha,
             const float* a, std::int64_t lda, const float* b, std::int64_t ldb, float beta,
             float* c, std::int64_t ldc);

// C[M, N] = alpha · op(A) · op(B) + beta · C: as gemm_rm, and op(A) = Aᵀ for A [K, M] when
// trans_a (the training kernels' weight and key gradients).
void gemm_rm_t(bool trans_a, bool trans_b, std::int64_t m, std::int64_t n, std::int64_t k,
               float alpha, const float* a, std::int64_t lda, const float* b, std::int64_t ldb,
               float beta, float* c, std::int64_t ldc);

}  // namespace vla::nn
