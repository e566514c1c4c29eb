#include "vla/nn/vit_kernel.h"

#include <cmath>
#include <cstring>
#include <vector>

#include "vla/nn/blas.h"
#include "vla/nn/decoder_kernel.h"  // grow(), plain_float()
#include "vla/nn/fast_math.h"
#include "vla/nn/packed_gemm.h"
#include "vla/nn/packed_weights.h"
#include "vla/nn/vit.h"

namespace vla::nn {
namespace {

// A biased projection the kernel reads directly: float weight and bias, no live adapter.
bool vit_plain_linear(const LinearImpl& l) {
  return plain_float(l.weight) && plain_float(l.bias) && (!l.has_adapter() || l.merged());
}

bool vit_plain_norm(const torch::nn::LayerNormImpl& n) {
  return plain_float(n.weight) && plain_float(n.bias);
}

const float* fptr(const torch::Tensor& t) {
  return t.data_ptr<float>();
}

void layer_norm(const torch::nn::LayerNormImpl& n, const float* x, std::int64_t rows,
                std::int64_t dim, float* out) {
  fast::layer_norm_rows(x, rows, dim, fptr(n.weight), fptr(n.bias),
                        static_cast<float>(n.options.eps()), out);
}

// y[M, N] = x[M, K] · Wᵀ + b (beta = 0) or y += x · Wᵀ + b (beta = 1), W [N, K] row-major.
void linear_rows(const float* x, std::int64_t m, std::int64_t k, const LinearImpl& l, float beta,
                 float* y, std::int64_t ldy) {
  const std::int64_t n = l.weight.size(0);
  weight_product(l.weight, fptr(l.weight), n, k, x, m, k, beta, y, ldy);
  const float* b = fptr(l.bias);
  for (std::int64_t i = 0; i < m; ++i) {
    float* row = y + i * ldy;
    for (std::int64_t j = 0; j < n; ++j) row[j] += b[j];
  }
}

// Pre-norm block over all images' rows x [B·N, D] in place: x += attn(ln1(x)); x += mlp(ln2(x)).
struct VitWorkspace {
  std::vector<float> norm, qkv, attn, scores, mlp;
};

void vit_layer(const VitLayerImpl& layer, float* x, std::int64_t images, std::int64_t patches,
               VitWorkspace& ws) {
  const AttentionImpl& att = *layer.self_attn;
  const AttentionOptions& o = att.options();
  const std::int64_t d = o.hidden_size, h = o.num_heads, dh = o.resolved_head_dim();
  const std::int64_t nq = h * dh, nqkv = 3 * nq, m = images * patches;
  const std::int64_t inter = layer.mlp->fc1->out_features();
  float* xn = grow(ws.norm, m * d);
  float* qkv = grow(ws.qkv, m * nqkv);
  float* attn = grow(ws.attn, m * nq);
  float* scores = grow(ws.scores, patches * patches);
  float* hid = grow(ws.mlp, m * inter);

  layer_norm(*layer.layer_norm1, x, m, d, xn);
  const float* wq = fptr(att.q_proj->weight);
  if (fptr(att.k_proj->weight) == wq + nq * d && fptr(att.v_proj->weight) == wq + 2 * nq * d) {
    weight_product(att.q_proj->weight, wq, nqkv, d, xn, m, d, 0.0f, qkv, nqkv);  // one product
  } else {
    weight_product(att.q_proj->weight, wq, nq, d, xn, m, d, 0.0f, qkv, nqkv);
    weight_product(att.k_proj->weight, fptr(att.k_proj->weight), nq, d, xn, m, d, 0.0f, qkv + nq,
                   nqkv);
    weight_product(att.v_proj->weight, fptr(att.v_proj->weight), nq, d, xn, m, d, 0.0f,
                   qkv + 2 * nq, nqkv);
  }
  const float* bq = fptr(att.q_proj->bias);
  const float* bk = fptr(att.k_proj->bias);
  const float* bv = fptr(att.v_proj->bias);
  for (std::int64_t i = 0; i < m; ++i) {
    float* row = qkv + i * nqkv;
    for (std::int64_t j = 0; j < nq; ++j) {
      row[j] += bq[j];
      row[nq + j] += bk[j];
      row[2 * nq + j] += bv[j];
    }
  }
  // Attention within each image, one head at a time: scores = q·kᵀ/√dh, softmax, · v.
  const float scale = static_cast<float>(1.0 / std::sqrt(static_cast<double>(dh)));
  for (std::int64_t b = 0; b < images; ++b) {
    const float* base = qkv + b * patches * nqkv;
    for (std::int64_t hd = 0; hd < h; ++hd) {
      const float* q = base + hd * dh;
      const float* k = base + nq + hd * dh;
      const float* v = base + 2 * nq + hd * dh;
      gemm_small(true, patches, patches, dh, scale, q, nqkv, k, nqkv, 0.0f, scores, patches);
      for (std::int64_t i = 0; i < patches; ++i) fast::softmax_row(scores + i * patches, patches);
      gemm_small(false, patches, dh, patches, 1.0f, scores, patches, v, nqkv, 0.0f,
                 attn + b * patches * nq + hd * dh, nq);
    }
  }
  linear_rows(attn, m, nq, *att.o_proj, 1.0f, x, d);  // residual: beta = 1 adds into x

  layer_norm(*layer.layer_norm2, x, m, d, xn);
  linear_rows(xn, m, d, *layer.mlp->fc1, 0.0f, hid, inter);
  fast::gelu_tanh(hid, m * inter);
  linear_rows(hid, m, inter, *layer.mlp->fc2, 1.0f, x, d);
}

}  // namespace

bool vit_kernel_supports(const VitEncoderImpl& vit, const torch::Tensor& images) {
  if (torch::GradMode::is_enabled() || images.scalar_type() != torch::kFloat ||
      !images.device().is_cpu()) {
    return false;
  }
  const auto& conv = *vit.patch_embedding();
  if (!plain_float(conv.weight) || (conv.bias.defined() && !plain_float(conv.bias)) ||
      !plain_float(vit.position_embedding()) || !vit_plain_norm(*vit.post_layernorm())) {
    return false;
  }
  for (const auto& layer : vit.layers()) {
    const AttentionImpl& a = *layer->self_attn;
    if (a.options().use_rope || a.options().num_kv_heads != a.options().num_heads ||
        !vit_plain_linear(*a.q_proj) || !vit_plain_linear(*a.k_proj) ||
        !vit_plain_linear(*a.v_proj) || !vit_plain_linear(*a.o_proj) ||
        !vit_plain_linear(*layer->mlp->fc1) || !vit_plain_linear(*layer->mlp->fc2) ||
        !vit_plain_norm(*layer->layer_norm1) || !vit_plain_norm(*layer->layer_norm2)) {
      return false;
    }
  }
  return true;
}

torch::Tensor vit_forward_kernel(const VitEncoderImpl& vit, const torch::Tensor& images) {
  const VitConfig& c = vit.config();
  const std::int64_t b = images.size(0), ch = c.channels, s = c.image_size, p = c.patch_size;
  const std::int64_t g = s / p, n = g * g, d = c.hidden_size, m = b * n, kp = ch * p * p;
  const torch::Tensor img = images.contiguous();
  const float* px = fptr(img);

  // im2col: row (image, patch) holds its C×P×P pixels in the conv weight's (c, ky, kx) order,
  // mapped from [0, 1] to [-1, 1] (SigLIP's normalisation, as eager).
  std::vector<float> cols(static_cast<std::size_t>(m * kp));
  for (std::int64_t bi = 0; bi < b; ++bi) {
    for (std::int64_t gy = 0; gy < g; ++gy) {
      for (std::int64_t gx = 0; gx < g; ++gx) {
        float* row = cols.data() + ((bi * n) + gy * g + gx) * kp;
        for (std::int64_t ci = 0; ci < ch; ++ci) {
          for (std::int64_t ky = 0; ky < p; ++ky) {
            const float* src = px + ((bi * ch + ci) * s + gy * p + ky) * s + gx * p;
            float* dst = row + (ci * p + ky) * p;
            for (std::int64_t kx = 0; kx < p; ++kx) dst[kx] = src[kx] * 2.0f - 1.0f;
          }
        }
      }
    }
  }
  torch::Tensor out = torch::empty({b, n, d}, torch::kFloat);
  float* x = out.data_ptr<float>();
  // x = cols · Wᵀ + conv bias + position, the sum started from bias + position (beta = 1).
  const auto& conv = *vit.patch_embedding();
  const float* pos = fptr(vit.position_embedding());
  const float* cb = conv.bias.defined() ? fptr(conv.bias) : nullptr;
  for (std::int64_t bi = 0; bi < b; ++bi) {
    for (std::int64_t i = 0; i < n; ++i) {
      float* row = x + (bi * n + i) * d;
      for (std::int64_t j = 0; j < d; ++j) row[j] = pos[i * d + j] + (cb ? cb[j] : 0.0f);
    }
  }
  weight_product(conv.weight, fptr(conv.weight), d, kp, cols.data(), m, kp, 1.0f, x, d);

  VitWorkspace ws;
  for (const auto& layer : vit.layers()) vit_layer(*layer, x, b, n, ws);
  layer_norm(*vit.post_layernorm(), x, m, d, x);
  return out;
}

}  // namespace vla::nn
