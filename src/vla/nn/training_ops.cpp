#include "vla/nn/training_ops.h"

#include <ATen/record_function.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <vector>

#include "vla/core/error.h"
#include "vla/nn/blas.h"
#include "vla/nn/decoder_kernel.h"
#include "vla/nn/fast_math.h"

namespace vla::nn {
namespace {

using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

std::atomic<bool> g_fused{true};

void require_float(const Tensor& t, const char* what) {
  if (!t.defined() || t.scalar_type() != torch::kFloat || !t.device().is_cpu()) {
    throw_invalid_argument(std::string(what) + ": expects a float CPU tensor");
  }
}

// A gradient that autograd may hand over undefined (an output nobody used) as zeros.
Tensor grad_or_zeros(const Tensor& g, const Tensor& like) {
  return g.defined() ? g.contiguous() : torch::zeros_like(like);
}

struct RmsNormFn : public torch::autograd::Function<RmsNormFn> {
  static Tensor forward(AutogradContext* ctx, const Tensor& x_in, const Tensor& w_in, double eps) {
    const Tensor x = x_in.contiguous(), w = w_in.contiguous();
    const std::int64_t c = x.size(-1), rows = c ? x.numel() / c : 0;
    Tensor y = torch::empty_like(x), r = torch::empty({rows}, torch::kFloat);
    const float *px = x.data_ptr<float>(), *pw = w.data_ptr<float>();
    float *py = y.data_ptr<float>(), *pr = r.data_ptr<float>();
    for (std::int64_t i = 0; i < rows; ++i) {
      const float* xi = px + i * c;
      double ss = 0;
      for (std::int64_t j = 0; j < c; ++j) ss += static_cast<double>(xi[j]) * xi[j];
      const float rr = 1.0f / std::sqrt(static_cast<float>(ss / static_cast<double>(c)) +
                                        static_cast<float>(eps));
      pr[i] = rr;
      for (std::int64_t j = 0; j < c; ++j) py[i * c + j] = xi[j] * rr * pw[j];
    }
    ctx->save_for_backward({x, w, r});
    return y;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const Tensor &x = saved[0], &w = saved[1], &r = saved[2];
    const Tensor gy = grad_or_zeros(grads[0], x);
    const std::int64_t c = x.size(-1), rows = c ? x.numel() / c : 0;
    Tensor gx = torch::empty_like(x);
    std::vector<double> gw(static_cast<std::size_t>(c), 0.0);
    const float *px = x.data_ptr<float>(), *pw = w.data_ptr<float>(), *pr = r.data_ptr<float>();
    const float* pg = gy.data_ptr<float>();
    float* pgx = gx.data_ptr<float>();
    // y = x·r·w with r = (mean(x²) + eps)^-½: dx = r·(g·w) − x·r³·mean(g·w·x), dw = Σ g·x·r.
    for (std::int64_t i = 0; i < rows; ++i) {
      const float *xi = px + i * c, *gi = pg + i * c;
      const float rr = pr[i];
      double dot = 0;
      for (std::int64_t j = 0; j < c; ++j) {
        dot += static_cast<double>(gi[j]) * pw[j] * xi[j];
        gw[static_cast<std::size_t>(j)] += static_cast<double>(gi[j]) * xi[j] * rr;
      }
      const float coeff = static_cast<float>(dot / static_cast<double>(c)) * rr * rr * rr;
      for (std::int64_t j = 0; j < c; ++j) pgx[i * c + j] = rr * (gi[j] * pw[j]) - xi[j] * coeff;
    }
    Tensor gwt = torch::empty({c}, torch::kFloat);
    for (std::int64_t j = 0; j < c; ++j)
      gwt.data_ptr<float>()[j] = static_cast<float>(gw[static_cast<std::size_t>(j)]);
    return {gx, gwt.view(w.sizes()), Tensor()};
  }
};

struct SwiGluFn : public torch::autograd::Function<SwiGluFn> {
  static Tensor forward(AutogradContext* ctx, const Tensor& gu_in) {
    const Tensor gu = gu_in.contiguous();
    const std::int64_t i2 = gu.size(-1), n = i2 / 2, rows = i2 ? gu.numel() / i2 : 0;
    if (i2 % 2 != 0) throw_invalid_argument("swiglu_fused: the last dimension must be even");
    auto sizes = gu.sizes().vec();
    sizes.back() = n;
    Tensor out = torch::empty(sizes, torch::kFloat);
    const float* p = gu.data_ptr<float>();
    float* po = out.data_ptr<float>();
    for (std::int64_t r = 0; r < rows; ++r)
      fast::silu_mul(p + r * i2, p + r * i2 + n, n, po + r * n);
    ctx->save_for_backward({gu});
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const Tensor gu = ctx->get_saved_variables()[0];
    const std::int64_t i2 = gu.size(-1), n = i2 / 2, rows = i2 ? gu.numel() / i2 : 0;
    auto sizes = gu.sizes().vec();
    sizes.back() = n;
    const Tensor gy = grads[0].defined() ? grads[0].contiguous() : torch::zeros(sizes);
    Tensor ggu = torch::empty_like(gu);
    std::vector<float> neg(static_cast<std::size_t>(n)), e(static_cast<std::size_t>(n));
    const float *p = gu.data_ptr<float>(), *pg = gy.data_ptr<float>();
    float* po = ggu.data_ptr<float>();
    for (std::int64_t r = 0; r < rows; ++r) {
      const float *g = p + r * i2, *u = g + n, *gr = pg + r * n;
      for (std::int64_t i = 0; i < n; ++i) neg[static_cast<std::size_t>(i)] = -g[i];
      fast::exp(neg.data(), n, e.data());
      float *dg = po + r * i2, *du = dg + n;
      // silu(g) = g·s, s = sigmoid(g); d silu / dg = s·(1 + g·(1 − s)).
      for (std::int64_t i = 0; i < n; ++i) {
        const float s = 1.0f / (1.0f + e[static_cast<std::size_t>(i)]);
        const float sg = g[i] * s;
        du[i] = gr[i] * sg;
        dg[i] = gr[i] * u[i] * (s * (1.0f + g[i] * (1.0f - s)));
      }
    }
    return {ggu};
  }
};

struct SplitHeadsFn : public torch::autograd::Function<SplitHeadsFn> {
  static variable_list forward(AutogradContext* ctx, const Tensor& qkv_in, const Tensor& cos,
                               const Tensor& sin, std::int64_t h, std::int64_t hkv,
                               std::int64_t dh) {
    const Tensor qkv = qkv_in.contiguous();
    const std::int64_t b = qkv.size(0), t = qkv.size(1), width = (h + 2 * hkv) * dh;
    if (qkv.dim() != 3 || qkv.size(2) != width) {
      throw_invalid_argument("split_heads_fused: qkv must be [B, T, (H + 2 Hkv)·Dh = " +
                             std::to_string(width) + "], got " + c10::str(qkv.sizes()));
    }
    const bool rope = cos.numel() > 0;
    Tensor q = torch::empty({b, h, t, dh}, torch::kFloat);
    Tensor k = torch::empty({b, hkv, t, dh}, torch::kFloat);
    Tensor v = torch::empty({b, hkv, t, dh}, torch::kFloat);
    float *pq = q.data_ptr<float>(), *pk = k.data_ptr<float>(), *pv = v.data_ptr<float>();
    const float* src = qkv.data_ptr<float>();
    const std::int64_t half = dh / 2;
    for (std::int64_t bi = 0; bi < b; ++bi) {
      const std::int64_t cb = rope && cos.size(0) == 1 ? 0 : bi;
      for (std::int64_t ti = 0; ti < t; ++ti) {
        const float* row = src + (bi * t + ti) * width;
        const float* c = rope ? cos.data_ptr<float>() + (cb * t + ti) * half : nullptr;
        const float* s = rope ? sin.data_ptr<float>() + (cb * t + ti) * half : nullptr;
        for (std::int64_t head = 0; head < h + 2 * hkv; ++head) {
          const float* x = row + head * dh;
          float* d = head < h         ? pq + ((bi * h + head) * t + ti) * dh
                     : head < h + hkv ? pk + ((bi * hkv + head - h) * t + ti) * dh
                                      : pv + ((bi * hkv + head - h - hkv) * t + ti) * dh;
          if (rope && head < h + hkv) {
            for (std::int64_t i = 0; i < half; ++i) {
              const float x1 = x[i], x2 = x[half + i];
              d[i] = x1 * c[i] - x2 * s[i];
              d[half + i] = x2 * c[i] + x1 * s[i];
            }
          } else {
            for (std::int64_t i = 0; i < dh; ++i) d[i] = x[i];
          }
        }
      }
    }
    ctx->save_for_backward({cos, sin});
    ctx->saved_data["h"] = h;
    ctx->saved_data["hkv"] = hkv;
    ctx->saved_data["b"] = b;
    ctx->saved_data["t"] = t;
    ctx->saved_data["dh"] = dh;
    return {q, k, v};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const Tensor &cos = saved[0], &sin = saved[1];
    const std::int64_t h = ctx->saved_data["h"].toInt(), hkv = ctx->saved_data["hkv"].toInt();
    const std::int64_t b = ctx->saved_data["b"].toInt(), t = ctx->saved_data["t"].toInt();
    const std::int64_t dh = ctx->saved_data["dh"].toInt(), half = dh / 2;
    const std::int64_t width = (h + 2 * hkv) * dh;
    const Tensor gq = grads[0].defined() ? grads[0].contiguous() : torch::zeros({b, h, t, dh});
    const Tensor gk = grads[1].defined() ? grads[1].contiguous() : torch::zeros({b, hkv, t, dh});
    const Tensor gv = grads[2].defined() ? grads[2].contiguous() : torch::zeros({b, hkv, t, dh});
    Tensor g = torch::empty({b, t, width}, torch::kFloat);
    const bool rope = cos.numel() > 0;
    const float *pq = gq.data_ptr<float>(), *pk = gk.data_ptr<float>(), *pv = gv.data_ptr<float>();
    float* dst = g.data_ptr<float>();
    for (std::int64_t bi = 0; bi < b; ++bi) {
      const std::int64_t cb = rope && cos.size(0) == 1 ? 0 : bi;
      for (std::int64_t ti = 0; ti < t; ++ti) {
        float* row = dst + (bi * t + ti) * width;
        const float* c = rope ? cos.data_ptr<float>() + (cb * t + ti) * half : nullptr;
        const float* s = rope ? sin.data_ptr<float>() + (cb * t + ti) * half : nullptr;
        for (std::int64_t head = 0; head < h + 2 * hkv; ++head) {
          float* d = row + head * dh;
          const float* y = head < h         ? pq + ((bi * h + head) * t + ti) * dh
                           : head < h + hkv ? pk + ((bi * hkv + head - h) * t + ti) * dh
                                            : pv + ((bi * hkv + head - h - hkv) * t + ti) * dh;
          if (rope && head < h + hkv) {  // the rotation's transpose
            for (std::int64_t i = 0; i < half; ++i) {
              const float y1 = y[i], y2 = y[half + i];
              d[i] = y1 * c[i] + y2 * s[i];
              d[half + i] = y2 * c[i] - y1 * s[i];
            }
          } else {
            for (std::int64_t i = 0; i < dh; ++i) d[i] = y[i];
          }
        }
      }
    }
    return {g, Tensor(), Tensor(), Tensor(), Tensor(), Tensor()};
  }
};

// Rows r of the [G·T, S] score block of one (batch, kv head) belong to query t = r % T.
struct AttentionFn : public torch::autograd::Function<AttentionFn> {
  static Tensor forward(AutogradContext* ctx, const Tensor& q_in, const Tensor& k_in,
                        const Tensor& v_in, const Tensor& mask_in, double scale) {
    const Tensor q = q_in.contiguous(), k = k_in.contiguous(), v = v_in.contiguous();
    const std::int64_t b = q.size(0), h = q.size(1), t = q.size(2), dh = q.size(3);
    const std::int64_t hkv = k.size(1), s = k.size(2);
    if (k.size(0) != b || v.sizes() != k.sizes() || k.size(3) != dh || h % hkv != 0) {
      throw_invalid_argument("attention_fused: q " + c10::str(q.sizes()) + ", k " +
                             c10::str(k.sizes()) + ", v " + c10::str(v.sizes()) +
                             " do not form grouped-query attention");
    }
    // An empty mask means none (autograd functions take defined tensors only).
    const Tensor mask = mask_in.numel() > 0 ? mask_in.to(torch::kBool).contiguous() : Tensor();
    if (mask.defined() && (mask.dim() != 3 || (mask.size(0) != 1 && mask.size(0) != b) ||
                           mask.size(1) != t || mask.size(2) != s)) {
      throw_invalid_argument("attention_fused: mask must be [B or 1, " + std::to_string(t) + ", " +
                             std::to_string(s) + "], got " + c10::str(mask.sizes()));
    }
    const std::int64_t g = h / hkv, rows = g * t;
    Tensor p = torch::empty({b, hkv, rows, s}, torch::kFloat);
    Tensor out = torch::empty({b, h, t, dh}, torch::kFloat);
    const float *pq = q.data_ptr<float>(), *pk = k.data_ptr<float>(), *pv = v.data_ptr<float>();
    float *pp = p.data_ptr<float>(), *po = out.data_ptr<float>();
    const auto alpha = static_cast<float>(scale);
    // The mask as an additive bias (0 / -1e30) per batch row: the score product adds it
    // (beta = 1), and -1e30 + score is -1e30, what masked_fill writes.
    std::vector<float> bias(mask.defined() ? static_cast<std::size_t>(t * s) : 0);
    for (std::int64_t bi = 0; bi < b; ++bi) {
      if (mask.defined() && (bi == 0 || mask.size(0) != 1)) {
        const bool* m = mask.data_ptr<bool>() + (mask.size(0) == 1 ? 0 : bi) * t * s;
        for (std::int64_t i = 0; i < t * s; ++i)
          bias[static_cast<std::size_t>(i)] = m[i] ? 0.0f : -1e30f;
      }
      for (std::int64_t j = 0; j < hkv; ++j) {
        const std::int64_t blk = bi * hkv + j;
        float* sc = pp + blk * rows * s;
        if (mask.defined()) {
          for (std::int64_t gi = 0; gi < g; ++gi)
            std::memcpy(sc + gi * t * s, bias.data(),
                        sizeof(float) * static_cast<std::size_t>(t * s));
        }
        // The group's G query heads are adjacent rows of q: one product for the group.
        gemm_rm(true, rows, s, dh, alpha, pq + blk * rows * dh, dh, pk + blk * s * dh, dh,
                mask.defined() ? 1.0f : 0.0f, sc, s);
        for (std::int64_t r = 0; r < rows; ++r) fast::softmax_row(sc + r * s, s);
        gemm_rm(false, rows, dh, s, 1.0f, sc, s, pv + blk * s * dh, dh, 0.0f, po + blk * rows * dh,
                dh);
      }
    }
    ctx->save_for_backward(
        {q, k, v, p, mask.defined() ? mask : torch::empty({0}, torch::kBool), out});
    ctx->saved_data["scale"] = scale;
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const Tensor &q = saved[0], &k = saved[1], &v = saved[2], &p = saved[3], &o = saved[5];
    const Tensor mask = saved[4].numel() > 0 ? saved[4] : Tensor();
    const auto alpha = static_cast<float>(ctx->saved_data["scale"].toDouble());
    const std::int64_t b = q.size(0), h = q.size(1), t = q.size(2), dh = q.size(3);
    const std::int64_t hkv = k.size(1), s = k.size(2), rows = (h / hkv) * t;
    const Tensor go = grad_or_zeros(grads[0], q);
    Tensor gq = torch::empty_like(q), gk = torch::empty_like(k), gv = torch::empty_like(v);
    std::vector<float> ds(static_cast<std::size_t>(rows * s));
    std::vector<char> dead(static_cast<std::size_t>(t), 0);
    const float *pq = q.data_ptr<float>(), *pk = k.data_ptr<float>(), *pv = v.data_ptr<float>();
    const float *pp = p.data_ptr<float>(), *pgo = go.data_ptr<float>(), *pov = o.data_ptr<float>();
    float *pgq = gq.data_ptr<float>(), *pgk = gk.data_ptr<float>(), *pgv = gv.data_ptr<float>();
    for (std::int64_t bi = 0; bi < b; ++bi) {
      if (mask.defined() && (bi == 0 || mask.size(0) != 1)) {
        // Fully masked query rows: masked_fill passes no gradient to any of their scores.
        const bool* m = mask.data_ptr<bool>() + (mask.size(0) == 1 ? 0 : bi) * t * s;
        for (std::int64_t ti = 0; ti < t; ++ti) {
          bool any = false;
          for (std::int64_t c = 0; c < s && !any; ++c) any = m[ti * s + c];
          dead[static_cast<std::size_t>(ti)] = any ? 0 : 1;
        }
      }
      for (std::int64_t j = 0; j < hkv; ++j) {
        const std::int64_t blk = bi * hkv + j;
        const float *pb = pp + blk * rows * s, *gob = pgo + blk * rows * dh;
        const float* ob = pov + blk * rows * dh;
        const float *qb = pq + blk * rows * dh, *kb = pk + blk * s * dh, *vb = pv + blk * s * dh;
        // dP = dO·Vᵀ; softmax: dS = P ⊙ (dP − Σ_c dP·P), and Σ_c dP·P = Σ_d dO·O (Dh terms, not
        // S). Masked scores have P = 0, so dS = 0 there, as masked_fill's backward gives.
        gemm_rm(true, rows, s, dh, 1.0f, gob, dh, vb, dh, 0.0f, ds.data(), s);
        for (std::int64_t r = 0; r < rows; ++r) {
          float* d = ds.data() + r * s;
          if (mask.defined() && dead[static_cast<std::size_t>(r % t)]) {
            std::memset(d, 0, sizeof(float) * static_cast<std::size_t>(s));
            continue;
          }
          const float* pr = pb + r * s;
          double dot = 0;
          for (std::int64_t c = 0; c < dh; ++c)
            dot += static_cast<double>(gob[r * dh + c]) * ob[r * dh + c];
          const auto fd = static_cast<float>(dot);
          for (std::int64_t c = 0; c < s; ++c) d[c] = pr[c] * (d[c] - fd);
        }
        gemm_rm(false, rows, dh, s, alpha, ds.data(), s, kb, dh, 0.0f, pgq + blk * rows * dh, dh);
        gemm_rm_t(true, false, s, dh, rows, alpha, ds.data(), s, qb, dh, 0.0f, pgk + blk * s * dh,
                  dh);
        gemm_rm_t(true, false, s, dh, rows, 1.0f, pb, s, gob, dh, 0.0f, pgv + blk * s * dh, dh);
      }
    }
    return {gq, gk, gv, Tensor(), Tensor()};
  }
};

}  // namespace

bool fused_training() {
  return g_fused.load(std::memory_order_relaxed);
}

void set_fused_training(bool on) {
  g_fused.store(on, std::memory_order_relaxed);
}

torch::Tensor rms_norm_fused(const torch::Tensor& x, const torch::Tensor& weight, double eps) {
  require_float(x, "rms_norm_fused");
  require_float(weight, "rms_norm_fused weight");
  if (weight.numel() != x.size(-1)) {
    throw_invalid_argument("rms_norm_fused: weight has " + std::to_string(weight.numel()) +
                           " values, x rows " + std::to_string(x.size(-1)));
  }
  RECORD_FUNCTION("vla::rms_norm_fused", std::vector<c10::IValue>());  // named in profiles
  return RmsNormFn::apply(x, weight, eps);
}

torch::Tensor swiglu_fused(const torch::Tensor& gate_up) {
  require_float(gate_up, "swiglu_fused");
  RECORD_FUNCTION("vla::swiglu_fused", std::vector<c10::IValue>());  // named in profiles
  return SwiGluFn::apply(gate_up);
}

std::pair<torch::Tensor, torch::Tensor> rope_tables(const torch::Tensor& positions,
                                                    std::int64_t head_dim, double theta) {
  const torch::Tensor pos = positions.to(torch::kLong).contiguous();
  if (pos.dim() != 2) throw_invalid_argument("rope_tables: positions must be [B, T]");
  const std::int64_t rows = pos.size(0), t = pos.size(1), half = head_dim / 2;
  torch::Tensor cos = torch::empty({rows, t, half}, torch::kFloat);
  torch::Tensor sin = torch::empty({rows, t, half}, torch::kFloat);
  for (std::int64_t r = 0; r < rows; ++r) {
    rope_table(pos.data_ptr<std::int64_t>() + r * t, t, head_dim, theta,
               cos.data_ptr<float>() + r * t * half, sin.data_ptr<float>() + r * t * half);
  }
  return {cos, sin};
}

Heads split_heads_fused(const torch::Tensor& qkv, std::int64_t num_heads, std::int64_t num_kv_heads,
                        std::int64_t head_dim, const torch::Tensor& cos, const torch::Tensor& sin) {
  require_float(qkv, "split_heads_fused");
  if (cos.defined() &&
      (cos.dim() != 3 || cos.size(1) != qkv.size(1) || cos.size(2) != head_dim / 2 ||
       !sin.defined() || sin.sizes() != cos.sizes())) {
    throw_invalid_argument("split_heads_fused: cos/sin must be [B or 1, T, Dh / 2]");
  }
  RECORD_FUNCTION("vla::split_heads_fused", std::vector<c10::IValue>());  // named in profiles
  const torch::Tensor none = torch::empty({0}, torch::kFloat);  // apply() takes defined tensors
  auto out = SplitHeadsFn::apply(qkv, cos.defined() ? cos.contiguous() : none,
                                 sin.defined() ? sin.contiguous() : none, num_heads, num_kv_heads,
                                 head_dim);
  return {out[0], out[1], out[2]};
}

torch::Tensor attention_fused(const torch::Tensor& q, const torch::Tensor& k,
                              const torch::Tensor& v, const torch::Tensor& mask, double scale) {
  require_float(q, "attention_fused q");
  require_float(k, "attention_fused k");
  require_float(v, "attention_fused v");
  if (q.dim() != 4 || k.dim() != 4 || v.dim() != 4)
    throw_invalid_argument("attention_fused: q, k, v must be [B, heads, T, Dh]");
  RECORD_FUNCTION("vla::attention_fused", std::vector<c10::IValue>());  // named in profiles
  return AttentionFn::apply(q, k, v, mask.defined() ? mask : torch::empty({0}, torch::kBool),
                            scale);
}

torch::Tensor fused_weight(std::initializer_list<torch::Tensor> weights) {
  return torch::cat(std::vector<torch::Tensor>(weights), 0);
}

}  // namespace vla::nn
