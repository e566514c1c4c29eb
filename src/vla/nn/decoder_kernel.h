// Inference kernels for the Llama-style decoder layer (llama.h): one batch row at a time on raw
// float buffers, with the matrix products on the packed AVX-512 kernel (packed_gemm.h; weights
// packed once, packed_weights.h) or, without AVX-512, straight to BLAS (blas.h), RoPE as a plain
// loop over cached tables and RMSNorm, softmax and SwiGLU as the vectorized loops of fast_math.h.
// They exist because at the policies' widths (64–256 channels, 8–80 tokens) eager libtorch spends
// its time in per-op dispatch and result-tensor allocation, not arithmetic; this path does one
// product call per projection (q/k/v fused when their weights are adjacent, see AttentionImpl) and
// allocates nothing once its workspace has grown.
//
// Contract: the same math as DecoderLayerImpl::forward within float rounding (the parity tests
// compare both paths and the PyTorch reference); used only where kernel_supports() says so —
// grad mode off, float CPU contiguous weights, no bias, no unmerged LoRA — callers keep the eager
// path for everything else (training, adapters, other dtypes).
#pragma once

#include <cstdint>
#include <vector>

#include "vla/nn/llama.h"

namespace vla::nn {

// Cached keys/values of one layer for one batch row: element (head, s, d) is at
// key[head * key_head_stride + s * key_row_stride + d] (value likewise).
struct KVRows {
  const float* key = nullptr;
  const float* value = nullptr;
  std::int64_t length = 0;
  std::int64_t key_head_stride = 0, key_row_stride = 0;
  std::int64_t value_head_stride = 0, value_row_stride = 0;
};

// Whether kv_rows() can read `kv` (float CPU [B, Hkv, S, Dh] with unit stride along Dh).
bool kv_rows_supported(const LayerKV& kv);
KVRows kv_rows(const LayerKV& kv, std::int64_t batch_row);

// Where a layer writes the keys (after RoPE) and values of its own T tokens: [Hkv, T, Dh] with
// the given head and row strides (for instance a slice of a preallocated cache).
struct KVOut {
  float* key = nullptr;
  float* value = nullptr;
  std::int64_t head_stride = 0, row_stride = 0;
};

// Scratch buffers; each grows to the largest shape seen and is then reused without allocation.
struct KernelWorkspace {
  std::vector<float> norm, qkv, attn, scores, mlp, key, value;
};

// Whether a kernel may read `t` as a raw buffer: defined, float, CPU, contiguous (the check
// behind kernel_supports and vit_kernel_supports).
bool plain_float(const torch::Tensor& t);

// Grows `v` to at least n floats and returns its data.
float* grow(std::vector<float>& v, std::int64_t n);

// RoPE tables for T tokens of one row: cos/sin [T, head_dim / 2], the frequencies of rope.h.
// Rows of positions 0…8191 come from a per-thread cache (same values), others are computed.
void rope_table(const std::int64_t* positions, std::int64_t t, std::int64_t head_dim, double theta,
                float* cos, float* sin);

// out[r] = x[r] / sqrt(mean(x[r]²) + eps) · weight for `rows` rows of `dim` values (may alias).
void rms_norm_rows(const float* x, std::int64_t rows, std::int64_t dim, const float* weight,
                   double eps, float* out);

// True when decoder_layer_kernel may run `layer` now (see the contract above).
bool kernel_supports(const DecoderLayerImpl& layer);

// One decoder layer over x [T, C] (row-major, updated in place) for one batch row. cos/sin: the
// row's RoPE tables; past: cached keys/values (length 0 = none), read in place, never copied;
// mask: [T, S + T] bools with row stride mask_row (nullptr = attend everywhere); out_kv: where
// this call's keys/values go (nullptr = workspace only).
void decoder_layer_kernel(DecoderLayerImpl& layer, float* x, std::int64_t t, const float* cos,
                          const float* sin, const KVRows& past, const bool* mask,
                          std::int64_t mask_row, const KVOut* out_kv, KernelWorkspace& ws);

}  // namespace vla::nn
