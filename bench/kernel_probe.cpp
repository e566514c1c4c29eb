// kernel_probe: before/after of the inference kernels' pieces in ONE process, timed as the
// minimum over many interleaved repetitions — the figure that survives a loaded machine, where
// the p50s of two separate `perf_suite` runs do not. One intra-op and one BLAS thread.
//   - vit.<config>.b<B>: VitEncoderImpl::forward_eager (before) vs the kernel (after), the nav
//     (64 px, patch 8) and tabletop (128 px, patch 16) encoders, 1 and 2 images per call.
//   - loops: the backbone prefill's softmax (4 heads × 70 × 70) and SwiGLU (70 × 344) per layer,
//     scalar std::exp as the decoder kernel had them (before) vs fast_math.h (after).
//   - backbone: the nav backbone (2 layers, 128 wide) prefill of 70 tokens on the kernel, with
//     the products on OpenBLAS (before: set_packed_gemm_enabled(false)) vs the packed AVX-512
//     kernel with packed-once weights (after), and the time of each piece of one layer.
//
//   build/bench/kernel_probe [--reps N]
#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "vla/nn/blas.h"
#include "vla/nn/decoder_kernel.h"
#include "vla/nn/fast_math.h"
#include "vla/nn/llama.h"
#include "vla/nn/packed_gemm.h"
#include "vla/nn/packed_weights.h"
#include "vla/nn/vit.h"

namespace {

using Clock = std::chrono::steady_clock;

double once_us(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

// Minimum of `reps` runs of each, alternating before/after so both see the same load.
void compare(const std::string& name, int reps, const std::function<void()>& before,
             const std::function<void()>& after) {
  double b = 1e30, a = 1e30;
  before();
  after();
  for (int i = 0; i < reps; ++i) {
    b = std::min(b, once_us(before));
    a = std::min(a, once_us(after));
  }
  std::printf("%-28s before %9.1f us  after %9.1f us  after/before %.2f\n", name.c_str(), b, a,
              a / b);
}

// The decoder kernel's loops before fast_math.h.
void softmax_scalar(float* r, std::int64_t len) {
  const float mx = *std::max_element(r, r + len);
  float sum = 0.0f;
  for (std::int64_t j = 0; j < len; ++j) {
    r[j] = std::exp(r[j] - mx);
    sum += r[j];
  }
  const float inv = 1.0f / sum;
  for (std::int64_t j = 0; j < len; ++j) r[j] *= inv;
}

void silu_scalar(float* r, std::int64_t inter) {
  for (std::int64_t j = 0; j < inter; ++j) {
    const float z = r[j];
    r[j] = z / (1.0f + std::exp(-z)) * r[inter + j];
  }
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 200;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--reps") reps = std::stoi(argv[i + 1]);
  torch::set_num_threads(1);
  // One BLAS thread as `vla bench` (OpenBLAS's own threads otherwise spin on the other core).
  using SetBlas = void (*)(int);
  if (auto set_blas = reinterpret_cast<SetBlas>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    set_blas(1);
  torch::manual_seed(0);
  c10::InferenceMode inference;
  std::printf("fast_math table: %s; min of %d interleaved runs\n", vla::nn::fast::isa(), reps);

  struct VitCase {
    const char* name;
    std::int64_t image, patch;
  };
  for (const VitCase& vc : {VitCase{"nav", 64, 8}, VitCase{"tabletop", 128, 16}}) {
    vla::nn::VitConfig c;
    c.image_size = vc.image;
    c.patch_size = vc.patch;
    c.hidden_size = 96;
    c.num_heads = 4;
    c.intermediate_size = 192;
    c.num_layers = 2;
    vla::nn::VitEncoder vit(c);
    vit->eval();
    for (std::int64_t b : {1, 2}) {
      torch::Tensor images = torch::rand({b, 3, vc.image, vc.image});
      compare(
          std::string("vit.") + vc.name + ".b" + std::to_string(b), reps,
          [&] { vit->forward_eager(images); }, [&] { vit->forward(images); });
    }
  }

  const std::int64_t t = 70, heads = 4, inter = 344;
  std::vector<float> scores(static_cast<std::size_t>(heads * t * t)), work(scores.size());
  for (std::size_t i = 0; i < scores.size(); ++i) scores[i] = std::sin(0.37f * i) * 4.0f;
  std::vector<float> gu(static_cast<std::size_t>(t * 2 * inter)), gwork(gu.size());
  for (std::size_t i = 0; i < gu.size(); ++i) gu[i] = std::cos(0.11f * i) * 3.0f;
  compare(
      "loops.softmax_4x70x70", reps,
      [&] {
        work = scores;
        for (std::int64_t r = 0; r < heads * t; ++r) softmax_scalar(work.data() + r * t, t);
      },
      [&] {
        work = scores;
        for (std::int64_t r = 0; r < heads * t; ++r)
          vla::nn::fast::softmax_row(work.data() + r * t, t);
      });
  compare(
      "loops.swiglu_70x344", reps,
      [&] {
        gwork = gu;
        for (std::int64_t r = 0; r < t; ++r) silu_scalar(gwork.data() + r * 2 * inter, inter);
      },
      [&] {
        gwork = gu;
        for (std::int64_t r = 0; r < t; ++r) {
          float* row = gwork.data() + r * 2 * inter;
          vla::nn::fast::silu_mul(row, row + inter, inter, row);
        }
      });

  vla::nn::LlamaConfig lc;
  lc.hidden_size = 128;
  lc.intermediate_size = 344;
  lc.num_layers = 2;
  lc.num_heads = 4;
  lc.num_kv_heads = 2;
  vla::nn::LlamaForCausalLM lm(lc);
  torch::Tensor x = torch::randn({1, t, 128});
  torch::Tensor pos = torch::arange(t, torch::kLong).unsqueeze(0);
  torch::Tensor mask = torch::ones({1, t, t}, torch::kBool);  // as bench_policy
  const bool packed = vla::nn::packed_gemm_supported();
  auto prefill = [&](bool on) {
    vla::nn::set_packed_gemm_enabled(on);
    vla::nn::KVCache kv;
    lm->forward_embeds(x, pos, mask, nullptr, &kv);
  };
  compare(
      "backbone.prefill_70", reps, [&] { prefill(false); }, [&] { prefill(packed); });
  vla::nn::set_packed_gemm_enabled(packed);
  // 55.76 MFLOP (bench/harness/flops.cpp: products and attention of the 2 layers).
  const double flop = 2 * (2.0 * t * 128 * 384 + 4.0 * t * t * 4 * 32 + 6.0 * t * 128 * inter);

  // One layer's pieces (the decoder kernel's calls on the same shapes), best of `reps`.
  auto best = [&](const std::function<void()>& f) {
    double b = 1e30;
    f();
    for (int i = 0; i < reps; ++i) b = std::min(b, once_us(f));
    return b;
  };
  struct Prod {
    const char* name;
    std::int64_t n, k;
  };
  std::printf("one layer, 70 tokens (us): openblas / packed\n");
  double layer_blas = 0, layer_packed = 0;
  for (const Prod& pr : {Prod{"qkv", 256, 128}, Prod{"o", 128, 128}, Prod{"gate_up", 688, 128},
                         Prod{"down", 128, 344}}) {
    std::vector<float> a(static_cast<std::size_t>(t * pr.k), 0.5f), y(t * pr.n);
    torch::Tensor w = torch::randn({pr.n, pr.k});
    const float* wp = w.data_ptr<float>();
    const double ob = best([&] {
      vla::nn::gemm_rm(true, t, pr.n, pr.k, 1.0f, a.data(), pr.k, wp, pr.k, 0.0f, y.data(), pr.n);
    });
    auto pk = packed ? vla::nn::packed_weight(w, wp, pr.n, pr.k) : nullptr;
    const double pb =
        pk ? best([&] { vla::nn::gemm_packed(t, 1.0f, a.data(), pr.k, *pk, 0.0f, y.data(), pr.n); })
           : ob;
    layer_blas += ob;
    layer_packed += pb;
    std::printf("  %-24s %7.1f / %7.1f   (%.0f / %.0f GFLOP/s)\n", pr.name, ob, pb,
                2e-3 * t * pr.n * pr.k / ob, 2e-3 * t * pr.n * pr.k / pb);
  }
  {  // attention, 4 heads over 2 kv heads: QKᵀ, mask, softmax, ·V, as the kernel runs it
    std::vector<float> qkv(static_cast<std::size_t>(t * 256), 0.1f), kv(2 * t * 32, 0.2f),
        sc(t * 80), out(t * 128);
    std::vector<unsigned char> mk(t * t, 1);
    auto attention = [&](bool on) {
      vla::nn::set_packed_gemm_enabled(on);
      // after: rows padded to 80 with -inf as the decoder kernel does (no partial vector)
      const std::int64_t lds = on ? (t + 15) / 16 * 16 : t;
      for (int h = 0; h < 4; ++h) {
        vla::nn::gemm_small(true, t, t, 32, 0.17f, qkv.data() + h * 32, 256,
                            kv.data() + (h / 2) * t * 32, 32, 0.0f, sc.data(), lds);
        for (std::int64_t i = 0; i < t; ++i) {
          float* r = sc.data() + i * lds;
          for (std::int64_t j = 0; j < t; ++j)
            if (!mk[i * t + j]) r[j] = -1e30f;
          std::fill(r + t, r + lds, -std::numeric_limits<float>::infinity());
          vla::nn::fast::softmax_row(r, lds);
        }
        vla::nn::gemm_small(false, t, 32, t, 1.0f, sc.data(), lds, kv.data() + (h / 2) * t * 32, 32,
                            0.0f, out.data() + h * 32, 128);
      }
    };
    const double ob = best([&] { attention(false); }), pb = best([&] { attention(packed); });
    vla::nn::set_packed_gemm_enabled(packed);
    layer_blas += ob;
    layer_packed += pb;
    std::printf("  %-24s %7.1f / %7.1f\n", "attention (4 heads)", ob, pb);
  }
  std::vector<float> hx(static_cast<std::size_t>(t * 128), 0.3f), hn(hx.size()), normw(128, 1.0f);
  const double norm =
      best([&] { vla::nn::rms_norm_rows(hx.data(), t, 128, normw.data(), 1e-6, hn.data()); });
  std::vector<float> swiglu_out(static_cast<std::size_t>(t * inter));
  const double swiglu = best([&] {
    for (std::int64_t r = 0; r < t; ++r) {
      const float* row = gu.data() + r * 2 * inter;
      vla::nn::fast::silu_mul(row, row + inter, inter, swiglu_out.data() + r * inter);
    }
  });
  std::vector<std::int64_t> positions(t);
  for (std::int64_t i = 0; i < t; ++i) positions[static_cast<std::size_t>(i)] = i;
  std::vector<float> cs(t * 16), sn(t * 16);
  const double rope_cached =
      best([&] { vla::nn::rope_table(positions.data(), t, 32, 10000.0, cs.data(), sn.data()); });
  const double rope_libm = best([&] {  // rope_table before the cache: libm per position
    for (std::int64_t i = 0; i < 16; ++i) {
      const float inv = std::pow(10000.0f, -(static_cast<float>(i) * static_cast<float>(2.0 / 32)));
      for (std::int64_t p = 0; p < t; ++p) {
        cs[p * 16 + i] = std::cos(static_cast<float>(p) * inv);
        sn[p * 16 + i] = std::sin(static_cast<float>(p) * inv);
      }
    }
  });
  std::printf("  %-24s %7.1f (x2 per layer)\n", "rms_norm 70x128", norm);
  std::printf("  %-24s %7.1f\n", "swiglu 70x344", swiglu);
  std::printf("  rope table per call      %7.1f (libm, before) / %.1f (cached)\n", rope_libm,
              rope_cached);
  layer_blas += 2 * norm + swiglu;
  layer_packed += 2 * norm + swiglu;
  const double whole_before = best([&] { prefill(false); });
  const double whole_after = best([&] { prefill(packed); });
  std::printf("  sum of the pieces x 2 layers %7.1f / %7.1f; whole prefill %7.1f / %7.1f\n",
              2 * layer_blas, 2 * layer_packed, whole_before, whole_after);
  std::printf("  rest (RoPE, K/V copies, wrapper) %7.1f / %7.1f\n", whole_before - 2 * layer_blas,
              whole_after - 2 * layer_packed);
  std::printf("backbone GFLOP/s %.1f / %.1f\n", flop / whole_before * 1e-3,
              flop / whole_after * 1e-3);
  return 0;
}
