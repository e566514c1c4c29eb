// kernel_probe: before/after of the inference kernels' pieces in ONE process, timed as the
// minimum over many interleaved repetitions — the figure that survives a loaded machine, where
// the p50s of two separate `perf_suite` runs do not. One intra-op and one BLAS thread.
//   - vit.<config>.b<B>: VitEncoderImpl::forward_eager (before) vs the kernel (after), the nav
//     (64 px, patch 8) and tabletop (128 px, patch 16) encoders, 1 and 2 images per call.
//   - loops: the backbone prefill's softmax (4 heads × 70 × 70) and SwiGLU (70 × 344) per layer,
//     scalar std::exp as the decoder kernel had them (before) vs fast_math.h (after).
//   - backbone: the nav backbone (2 layers, 128 wide) prefill of 70 tokens on the kernel.
//
//   build/bench/kernel_probe [--reps N]
#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "vla/nn/fast_math.h"
#include "vla/nn/llama.h"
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
  double best = 1e30;
  for (int i = 0; i < reps; ++i) {
    vla::nn::KVCache kv;
    best = std::min(best, once_us([&] { lm->forward_embeds(x, pos, {}, nullptr, &kv); }));
  }
  std::printf("%-28s kernel %9.1f us\n", "backbone.prefill_70", best);
  return 0;
}
