// Packed-once weights for the inference kernels: the PackedB (packed_gemm.h) of a Linear weight W
// [N, K] (y = x · Wᵀ), made at its first use and reused while the weight is unchanged.
//
// Why: inference weights are constant, and packing W (a transposing copy of N·K floats) costs
// about a third of a product at M = 70; packing once leaves the product alone.
//
// Contract:
// - packed_weight(owner, w, n, k) returns the packing of the N×K row-major floats at `w` (a
//   slice of owner's storage: fused q/k/v or gate/up read as one matrix), or nullptr when the
//   packed kernel is off (packed_gemm_enabled()). The result stays valid while the caller holds
//   it.
// - An entry is reused only while owner's version counter (every in-place torch op, copy_
//   loading, LoRA merge bumps it) and 32 sampled values (raw-pointer writers such as
//   vla::train::AdamW do not bump it; inference tensors have no counter) are unchanged;
//   otherwise W is packed again. A raw write that changes none of the sampled values is not
//   seen: writers through raw pointers should bump the version
//   (`t.unsafeGetTensorImpl()->bump_version()`).
// - The cache holds a reference to owner's storage, so its address cannot be reused while an
//   entry exists; entries whose storage nobody else holds are dropped on the next miss.
// - Thread-safe (one mutex; lookups do not allocate).
#pragma once

#include <torch/torch.h>

#include <cstddef>
#include <cstdint>
#include <memory>

#include "vla/nn/packed_gemm.h"

namespace vla::nn {

std::shared_ptr<const PackedB> packed_weight(const torch::Tensor& owner, const float* w,
                                             std::int64_t n, std::int64_t k);

// y[M, N] = x[M, K] · Wᵀ + beta · y (x, y row-major with strides ldx, ldy) for the N×K row-major
// floats at w, a slice of owner: the packed-once weight where the packed kernel is on, else
// gemm_rm (blas.h). The inference kernels' weight products.
void weight_product(const torch::Tensor& owner, const float* w, std::int64_t n, std::int64_t k,
                    const float* x, std::int64_t m, std::int64_t ldx, float beta, float* y,
                    std::int64_t ldy);

// Cache size and reset (tests).
std::size_t packed_weight_count();
void clear_packed_weights();

}  // namespace vla::nn
