// The packed small-M product (packed_gemm.h) and its packed-once weights (packed_weights.h)
// against gemm_rm (OpenBLAS) on odd shapes, strided operands, alpha/beta; the switch that forces
// the gemm_rm fallback (what a CPU without AVX-512 runs); and the decoder kernel on the nav
// backbone's shapes with the packed kernel on and off, against the eager decoder.
#include "vla/nn/packed_gemm.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <limits>
#include <vector>

#include "vla/nn/attention_mask.h"
#include "vla/nn/blas.h"
#include "vla/nn/decoder_kernel.h"
#include "vla/nn/llama.h"
#include "vla/nn/packed_weights.h"

namespace vla::nn {
namespace {

// Restores the process-wide switch whatever a test does.
struct PackedSwitch {
  explicit PackedSwitch(bool on) { set_packed_gemm_enabled(on); }
  ~PackedSwitch() { set_packed_gemm_enabled(true); }
};

std::vector<float> random_values(std::size_t n, unsigned seed) {
  std::vector<float> v(n);
  unsigned s = seed * 2654435761u + 1;
  for (float& x : v) {
    s = s * 1664525u + 1013904223u;
    x = static_cast<float>(s >> 8) / static_cast<float>(1u << 24) * 2.0f - 1.0f;
  }
  return v;
}

struct Case {
  std::int64_t m, n, k;
};

// gemm_small (packed when enabled) vs gemm_rm on the same operands, both transposes, strided A,
// B and C, beta 0 / 1 / 0.5 and alpha 1 / 0.7; C's padding between rows must stay untouched.
void check_against_blas(bool packed) {
  PackedSwitch sw(packed);
  ASSERT_EQ(packed_gemm_enabled(), packed);
  const Case cases[] = {{1, 1, 1},      {1, 37, 19},  {7, 5, 3},      {7, 33, 17},
                        {70, 70, 32},   {70, 32, 70}, {70, 256, 128}, {71, 100, 129},
                        {71, 688, 128}, {13, 16, 344}};
  unsigned seed = 1;
  for (const Case& cs : cases) {
    for (bool trans_b : {true, false}) {
      for (float beta : {0.0f, 1.0f, 0.5f}) {
        for (float alpha : {1.0f, 0.7f}) {
          const std::int64_t lda = cs.k + 3, ldc = cs.n + 5;
          const std::int64_t ldb = (trans_b ? cs.k : cs.n) + 2;
          const std::int64_t brows = trans_b ? cs.n : cs.k;
          auto a = random_values(static_cast<std::size_t>(cs.m * lda), seed++);
          auto b = random_values(static_cast<std::size_t>(brows * ldb), seed++);
          auto c0 = random_values(static_cast<std::size_t>(cs.m * ldc), seed++);
          if (beta == 0.0f) c0[0] = std::numeric_limits<float>::quiet_NaN();  // must not leak
          std::vector<float> want = c0, got = c0;
          gemm_rm(trans_b, cs.m, cs.n, cs.k, alpha, a.data(), lda, b.data(), ldb, beta, want.data(),
                  ldc);
          gemm_small(trans_b, cs.m, cs.n, cs.k, alpha, a.data(), lda, b.data(), ldb, beta,
                     got.data(), ldc);
          const float tol = 2e-6f * static_cast<float>(cs.k) + 1e-6f;
          for (std::int64_t i = 0; i < cs.m; ++i) {
            for (std::int64_t j = 0; j < ldc; ++j) {
              const std::size_t at = static_cast<std::size_t>(i * ldc + j);
              if (j >= cs.n) {
                ASSERT_EQ(got[at], c0[at]) << "padding written at " << i << "," << j;
                continue;
              }
              ASSERT_FALSE(std::isnan(got[at]));
              ASSERT_NEAR(got[at], want[at], tol)
                  << "m " << cs.m << " n " << cs.n << " k " << cs.k << " trans_b " << trans_b
                  << " beta " << beta << " alpha " << alpha << " at " << i << "," << j;
            }
          }
        }
      }
    }
  }
}

TEST(PackedGemm, MatchesBlasOnOddShapes) {
  if (!packed_gemm_supported()) GTEST_SKIP() << "this CPU has no AVX-512F: the fallback test runs";
  check_against_blas(true);
}

TEST(PackedGemm, FallbackSwitchUsesBlas) {
  PackedSwitch sw(false);
  EXPECT_FALSE(packed_gemm_enabled());
  torch::Tensor w = torch::randn({8, 4});
  EXPECT_EQ(packed_weight(w, w.data_ptr<float>(), 8, 4), nullptr);
  check_against_blas(false);
}

TEST(PackedGemm, PackedMatrixLayoutAndErrors) {
  const std::int64_t n = 37, k = 5;
  auto b = random_values(static_cast<std::size_t>(n * k), 9);
  PackedB p;
  pack_b(true, n, k, b.data(), k, p);
  EXPECT_EQ(p.panels(), 2);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p.data()) % 64, 0u);
  for (std::int64_t col = 0; col < 64; ++col) {
    for (std::int64_t kk = 0; kk < k; ++kk) {
      const float v = p.data()[((col / 32) * k + kk) * 32 + col % 32];
      EXPECT_EQ(v, col < n ? b[static_cast<std::size_t>(col * k + kk)] : 0.0f);
    }
  }
  if (packed_gemm_supported()) {
    std::vector<float> a(4), c(4);
    EXPECT_THROW(gemm_packed(1, 1.0f, a.data(), 2, p, 0.0f, c.data(), n), std::exception);
  }
}

TEST(PackedWeights, PacksOnceAndRepacksWhenTheWeightChanges) {
  if (!packed_gemm_supported()) GTEST_SKIP() << "this CPU has no AVX-512F";
  PackedSwitch on(true);  // whatever VLA_PACKED_GEMM says
  clear_packed_weights();
  torch::Tensor w = torch::randn({40, 24});
  const float* data = w.data_ptr<float>();
  auto first = packed_weight(w, data, 40, 24);
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(packed_weight(w, data, 40, 24), first);  // reused
  EXPECT_EQ(packed_weight_count(), 1u);

  auto product_matches = [&](const PackedB& p) {
    auto a = random_values(3 * 24, 4);
    std::vector<float> want(3 * 40), got(3 * 40);
    gemm_rm(true, 3, 40, 24, 1.0f, a.data(), 24, data, 24, 0.0f, want.data(), 40);
    gemm_packed(3, 1.0f, a.data(), 24, p, 0.0f, got.data(), 40);
    for (std::size_t i = 0; i < want.size(); ++i)
      if (std::fabs(want[i] - got[i]) > 1e-4f) return false;
    return true;
  };
  {
    torch::NoGradGuard g;
    w.mul_(2.0);  // in place: the version counter moves
  }
  auto second = packed_weight(w, data, 40, 24);
  EXPECT_NE(second, first);
  EXPECT_TRUE(product_matches(*second));
  // A raw-pointer write (as vla::train::AdamW does) leaves the version alone; the samples see it.
  for (std::int64_t i = 0; i < 40 * 24; ++i) w.data_ptr<float>()[i] += 0.25f;
  auto third = packed_weight(w, data, 40, 24);
  EXPECT_NE(third, second);
  EXPECT_TRUE(product_matches(*third));

  // Dead weights leave the cache at the next miss.
  w = torch::Tensor();
  torch::Tensor other = torch::randn({8, 8});
  packed_weight(other, other.data_ptr<float>(), 8, 8);
  EXPECT_EQ(packed_weight_count(), 1u);

  // Inference tensors (no version counter): packed, and repacked when the samples change.
  torch::Tensor inference;
  {
    c10::InferenceMode im;
    inference = torch::randn({8, 8});
  }
  auto inf1 = packed_weight(inference, inference.data_ptr<float>(), 8, 8);
  ASSERT_NE(inf1, nullptr);
  EXPECT_EQ(packed_weight(inference, inference.data_ptr<float>(), 8, 8), inf1);
  inference.data_ptr<float>()[0] += 1.0f;
  EXPECT_NE(packed_weight(inference, inference.data_ptr<float>(), 8, 8), inf1);
}

// The nav backbone's shapes (hidden 128, 4 heads, 2 kv heads, MLP 344): a masked prefill of 70
// and 71 tokens and a decode step over the cache, kernel with the packed product on and off,
// both against the eager decoder.
TEST(PackedGemm, DecoderKernelMatchesEagerWithPackedOnAndOff) {
  torch::manual_seed(5);
  LlamaConfig c;
  c.vocab_size = 50;
  c.hidden_size = 128;
  c.intermediate_size = 344;
  c.num_layers = 2;
  c.num_heads = 4;
  c.num_kv_heads = 2;
  LlamaForCausalLM lm(c);
  for (auto& p : lm->parameters()) {
    torch::NoGradGuard g;
    if (p.dim() == 1) p.uniform_(0.5, 1.5);
  }
  auto diff = [](const torch::Tensor& a, const torch::Tensor& b) {
    return (a - b).abs().max().item<double>();
  };
  for (std::int64_t t : {70, 71}) {
    torch::Tensor x = torch::randn({1, t, 128});
    torch::Tensor pos = torch::arange(t, torch::kLong).unsqueeze(0);
    torch::Tensor valid = torch::ones({1, t}, torch::kBool);
    valid[0][t - 1] = false;
    torch::Tensor mask = causal_mask(t) & valid.unsqueeze(1);
    torch::Tensor step = torch::randn({1, 1, 128});
    torch::Tensor step_pos = torch::full({1, 1}, t, torch::kLong);
    KVCache eager_kv, eager_step_kv;
    torch::Tensor eager = lm->forward_embeds(x, pos, mask, nullptr, &eager_kv).detach();
    torch::Tensor eager_step =
        lm->forward_embeds(step, step_pos, {}, &eager_kv, &eager_step_kv).detach();
    for (bool packed : {true, false}) {
      PackedSwitch sw(packed);
      torch::NoGradGuard g;
      KVCache kv, step_kv;
      torch::Tensor out = lm->forward_embeds(x, pos, mask, nullptr, &kv);
      EXPECT_LT(diff(out, eager), 2e-5) << "t " << t << " packed " << packed;
      for (std::size_t i = 0; i < 2; ++i) {
        EXPECT_LT(diff(kv.layers[i].key, eager_kv.layers[i].key.detach()), 2e-5);
        EXPECT_LT(diff(kv.layers[i].value, eager_kv.layers[i].value.detach()), 2e-5);
      }
      torch::Tensor out_step = lm->forward_embeds(step, step_pos, {}, &kv, &step_kv);
      EXPECT_LT(diff(out_step, eager_step), 2e-5) << "decode step, packed " << packed;
    }
  }
  // A raw-pointer weight update (an optimizer step) between two inference calls is followed.
  {
    torch::NoGradGuard g;
    torch::Tensor x = torch::randn({1, 9, 128});
    torch::Tensor pos = torch::arange(9, torch::kLong).unsqueeze(0);
    lm->forward_embeds(x, pos, {}, nullptr, nullptr);  // packs
    torch::Tensor& w = lm->model->layer_list[0]->mlp->down_proj->weight;
    float* raw = w.data_ptr<float>();
    for (std::int64_t i = 0; i < w.numel(); ++i) raw[i] *= 1.5f;
    torch::Tensor kernel = lm->forward_embeds(x, pos, {}, nullptr, nullptr);
    torch::GradMode::set_enabled(true);
    torch::Tensor eager = lm->forward_embeds(x, pos, {}, nullptr, nullptr).detach();
    torch::GradMode::set_enabled(false);
    EXPECT_LT(diff(kernel, eager), 2e-5);
  }
}

}  // namespace
}  // namespace vla::nn
