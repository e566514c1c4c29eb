#include "vla/nn/decoder_kernel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "vla/core/error.h"
#include "vla/nn/blas.h"
#include "vla/nn/fast_math.h"
#include "vla/nn/packed_gemm.h"
#include "vla/nn/packed_weights.h"

namespace vla::nn {
namespace {

// A projection the kernel can read directly: float weight, no bias, no live adapter.
bool plain_linear(const LinearImpl& l) {
  return plain_float(l.weight) && !l.bias.defined() && (!l.has_adapter() || l.merged());
}

const float* data(const torch::Tensor& t) {
  return t.data_ptr<float>();
}

// y[T, N] (row stride ldy) = x[T, K] · Wᵀ + beta · y for the N×K row-major floats at w, a slice
// of owner's storage: the packed-once weight (packed_weights.h) when the packed kernel is on,
// else straight to BLAS.
void linear(const torch::Tensor& owner, const float* w, std::int64_t n, const float* x,
            std::int64_t t, std::int64_t k, std::int64_t ldx, float beta, float* y,
            std::int64_t ldy) {
  weight_product(owner, w, n, k, x, t, ldx, beta, y, ldy);
}

void project(const float* x, std::int64_t t, std::int64_t k, const torch::Tensor& w, float beta,
             float* y, std::int64_t ldy) {
  linear(w, data(w), w.size(0), x, t, k, k, beta, y, ldy);
}

// Rotates one head vector in place (rope.h's rotate_half layout).
void rope_inplace(float* v, const float* cos, const float* sin, std::int64_t half) {
  for (std::int64_t i = 0; i < half; ++i) {
    const float x1 = v[i], x2 = v[i + half];
    v[i] = x1 * cos[i] - x2 * sin[i];
    v[i + half] = x2 * cos[i] + x1 * sin[i];
  }
}

}  // namespace

bool plain_float(const torch::Tensor& t) {
  return t.defined() && t.scalar_type() == torch::kFloat && t.device().is_cpu() &&
         t.is_contiguous();
}

float* grow(std::vector<float>& v, std::int64_t n) {
  if (static_cast<std::int64_t>(v.size()) < n) v.resize(static_cast<std::size_t>(n));
  return v.data();
}

bool kv_rows_supported(const LayerKV& kv) {
  auto ok = [](const torch::Tensor& t) {
    return t.defined() && t.scalar_type() == torch::kFloat && t.device().is_cpu() && t.dim() == 4 &&
           (t.stride(3) == 1 || t.size(3) == 1);
  };
  return ok(kv.key) && ok(kv.value);
}

KVRows kv_rows(const LayerKV& kv, std::int64_t b) {
  KVRows r;
  r.key = kv.key.data_ptr<float>() + b * kv.key.stride(0);
  r.value = kv.value.data_ptr<float>() + b * kv.value.stride(0);
  r.length = kv.key.size(2);
  r.key_head_stride = kv.key.stride(1);
  r.key_row_stride = kv.key.stride(2);
  r.value_head_stride = kv.value.stride(1);
  r.value_row_stride = kv.value.stride(2);
  return r;
}

namespace {

// cos/sin of one position's angles: rope.h's pow(theta, -arange(half) · 2/dh) in float, times the
// float position.
void rope_row(std::int64_t position, std::int64_t head_dim, double theta, float* cos, float* sin) {
  const std::int64_t half = head_dim / 2;
  for (std::int64_t i = 0; i < half; ++i) {
    const float inv = std::pow(
        static_cast<float>(theta),
        -(static_cast<float>(i) * static_cast<float>(2.0 / static_cast<double>(head_dim))));
    const float a = static_cast<float>(position) * inv;
    cos[i] = std::cos(a);
    sin[i] = std::sin(a);
  }
}

// Rows for positions [0, count) of one (head_dim, theta), grown on demand: a prefill of 70 tokens
// took ~2 × 1120 libm calls per call before; now it is a copy. Per thread, so no lock.
struct RopeCache {
  std::int64_t head_dim = 0;
  double theta = 0.0;
  std::int64_t count = 0;
  std::vector<float> cos, sin;
};
constexpr std::int64_t kRopeCacheMax = 8192;  // positions beyond are computed per call

}  // namespace

void rope_table(const std::int64_t* positions, std::int64_t t, std::int64_t head_dim, double theta,
                float* cos, float* sin) {
  const std::int64_t half = head_dim / 2;
  thread_local RopeCache cache;
  if (cache.head_dim != head_dim || cache.theta != theta)
    cache = RopeCache{head_dim, theta, 0, {}, {}};
  std::int64_t need = 0;
  for (std::int64_t p = 0; p < t; ++p)
    if (positions[p] >= 0 && positions[p] < kRopeCacheMax) need = std::max(need, positions[p] + 1);
  if (need > cache.count) {
    cache.cos.resize(static_cast<std::size_t>(need * half));
    cache.sin.resize(cache.cos.size());
    for (std::int64_t p = cache.count; p < need; ++p)
      rope_row(p, head_dim, theta, cache.cos.data() + p * half, cache.sin.data() + p * half);
    cache.count = need;
  }
  for (std::int64_t p = 0; p < t; ++p) {
    const std::int64_t pos = positions[p];
    if (pos >= 0 && pos < cache.count) {
      std::memcpy(cos + p * half, cache.cos.data() + pos * half,
                  sizeof(float) * static_cast<std::size_t>(half));
      std::memcpy(sin + p * half, cache.sin.data() + pos * half,
                  sizeof(float) * static_cast<std::size_t>(half));
    } else {
      rope_row(pos, head_dim, theta, cos + p * half, sin + p * half);
    }
  }
}

void rms_norm_rows(const float* x, std::int64_t rows, std::int64_t dim, const float* weight,
                   double eps, float* out) {
  fast::rms_norm_rows(x, rows, dim, weight, static_cast<float>(eps), out);
}

bool kernel_supports(const DecoderLayerImpl& layer) {
  if (torch::GradMode::is_enabled()) return false;
  auto& a = *layer.self_attn;
  auto& m = *layer.mlp;
  return a.options().use_rope && plain_linear(*a.q_proj) && plain_linear(*a.k_proj) &&
         plain_linear(*a.v_proj) && plain_linear(*a.o_proj) && plain_linear(*m.gate_proj) &&
         plain_linear(*m.up_proj) && plain_linear(*m.down_proj) &&
         plain_float(layer.input_layernorm->weight) &&
         plain_float(layer.post_attention_layernorm->weight);
}

void decoder_layer_kernel(DecoderLayerImpl& layer, float* x, std::int64_t t, const float* cos,
                          const float* sin, const KVRows& past, const bool* mask,
                          std::int64_t mask_row, const KVOut* out_kv, KernelWorkspace& ws) {
  auto& att = *layer.self_attn;
  auto& mlp = *layer.mlp;
  const AttentionOptions& o = att.options();
  const std::int64_t c = o.hidden_size, h = o.num_heads, hkv = o.num_kv_heads;
  const std::int64_t dh = o.resolved_head_dim(), g = h / hkv, half = dh / 2;
  const std::int64_t nq = h * dh, nkv = hkv * dh, nqkv = nq + 2 * nkv;
  const std::int64_t s = past.length, len = s + t;
  const std::int64_t inter = mlp.gate_proj->out_features();

  float* xn = grow(ws.norm, t * c);
  float* qkv = grow(ws.qkv, t * nqkv);
  float* attn = grow(ws.attn, t * nq);
  // Score rows padded to whole 16-float vectors with -inf (weight exactly 0, and the softmax sums
  // come out bit-identical): fast::softmax_row then has no partial-vector tail, which cost it 3×
  // at len = 70 (36 vs 13 µs for 280 rows).
  const std::int64_t lds = (len + 15) / 16 * 16;
  float* scores = grow(ws.scores, t * lds);
  float* gu = grow(ws.mlp, t * 2 * inter);
  KVOut kv_local;
  if (out_kv == nullptr) {
    kv_local = {grow(ws.key, hkv * t * dh), grow(ws.value, hkv * t * dh), t * dh, dh};
    out_kv = &kv_local;
  }

  // Attention block: x += o_proj(attention(rope(q), rope(k), v)) of norm(x).
  rms_norm_rows(x, t, c, data(layer.input_layernorm->weight), layer.input_layernorm->eps(), xn);
  const float* wq = data(att.q_proj->weight);
  if (data(att.k_proj->weight) == wq + nq * c && data(att.v_proj->weight) == wq + (nq + nkv) * c) {
    linear(att.q_proj->weight, wq, nqkv, xn, t, c, c, 0.0f, qkv, nqkv);  // one fused product
  } else {
    project(xn, t, c, att.q_proj->weight, 0.0f, qkv, nqkv);
    project(xn, t, c, att.k_proj->weight, 0.0f, qkv + nq, nqkv);
    project(xn, t, c, att.v_proj->weight, 0.0f, qkv + nq + nkv, nqkv);
  }
  for (std::int64_t i = 0; i < t; ++i) {
    float* row = qkv + i * nqkv;
    const float* ci = cos + i * half;
    const float* si = sin + i * half;
    for (std::int64_t hd = 0; hd < h; ++hd) rope_inplace(row + hd * dh, ci, si, half);
    for (std::int64_t hd = 0; hd < hkv; ++hd) {
      float* k = row + nq + hd * dh;
      rope_inplace(k, ci, si, half);
      std::memcpy(out_kv->key + hd * out_kv->head_stride + i * out_kv->row_stride, k,
                  sizeof(float) * static_cast<std::size_t>(dh));
      std::memcpy(out_kv->value + hd * out_kv->head_stride + i * out_kv->row_stride,
                  row + nq + nkv + hd * dh, sizeof(float) * static_cast<std::size_t>(dh));
    }
  }
  const float scale = static_cast<float>(1.0 / std::sqrt(static_cast<double>(dh)));
  for (std::int64_t hd = 0; hd < h; ++hd) {
    const std::int64_t kvh = hd / g;  // query heads of one group share a kv head
    const float* q = qkv + hd * dh;
    const float* knew = out_kv->key + kvh * out_kv->head_stride;
    const float* vnew = out_kv->value + kvh * out_kv->head_stride;
    // Scores against the cached keys, then against this call's: no concatenation.
    if (s > 0) {
      gemm_small(true, t, s, dh, scale, q, nqkv, past.key + kvh * past.key_head_stride,
                 past.key_row_stride, 0.0f, scores, lds);
    }
    gemm_small(true, t, t, dh, scale, q, nqkv, knew, out_kv->row_stride, 0.0f, scores + s, lds);
    for (std::int64_t i = 0; i < t; ++i) {
      float* r = scores + i * lds;
      if (mask != nullptr) {
        const bool* mr = mask + i * mask_row;
        // Most rows attend everywhere (the prefix is bidirectional): one memchr finds them.
        if (std::memchr(mr, 0, static_cast<std::size_t>(len)) != nullptr) {
          for (std::int64_t j = 0; j < len; ++j)
            if (!mr[j]) r[j] = -1e30f;  // as grouped_attention: a fully masked row is uniform
        }
      }
      std::fill(r + len, r + lds, -std::numeric_limits<float>::infinity());
      fast::softmax_row(r, lds);
    }
    float* out = attn + hd * dh;
    if (s > 0) {
      gemm_small(false, t, dh, s, 1.0f, scores, lds, past.value + kvh * past.value_head_stride,
                 past.value_row_stride, 0.0f, out, nq);
    }
    gemm_small(false, t, dh, t, 1.0f, scores + s, lds, vnew, out_kv->row_stride,
               s > 0 ? 1.0f : 0.0f, out, nq);
  }
  project(attn, t, nq, att.o_proj->weight, 1.0f, x, c);  // residual: beta = 1 adds into x

  // MLP block: x += down(silu(gate(n)) · up(n)), n = norm(x).
  rms_norm_rows(x, t, c, data(layer.post_attention_layernorm->weight),
                layer.post_attention_layernorm->eps(), xn);
  const float* wg = data(mlp.gate_proj->weight);
  if (data(mlp.up_proj->weight) == wg + inter * c) {
    linear(mlp.gate_proj->weight, wg, 2 * inter, xn, t, c, c, 0.0f, gu, 2 * inter);
  } else {
    project(xn, t, c, mlp.gate_proj->weight, 0.0f, gu, 2 * inter);
    project(xn, t, c, mlp.up_proj->weight, 0.0f, gu + inter, 2 * inter);
  }
  for (std::int64_t i = 0; i < t; ++i) {
    float* r = gu + i * 2 * inter;
    fast::silu_mul(r, r + inter, inter, r);  // silu(gate) · up, into the gate half
  }
  linear(mlp.down_proj->weight, data(mlp.down_proj->weight), c, gu, t, inter, 2 * inter, 1.0f, x,
         c);
}

}  // namespace vla::nn
