// The vectorized loops of fast_math.h against double-precision references and torch: exp over a
// dense sweep of its whole range and at its edges, softmax rows (sums, masked entries, the fully
// masked row), SiLU·up, GELU-tanh, LayerNorm and RMSNorm rows, in place and at lengths that are
// and are not multiples of the vector width — for every instruction-set table this CPU can run
// (kernels_for), not only the one the free functions pick.
#include "vla/nn/fast_math.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace vla::nn {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

double rel_err(double got, double want) {
  return std::abs(got - want) / std::max(std::abs(want), 1e-30);
}

std::vector<float> random_values(std::size_t n, float lo, float hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = d(rng);
  return v;
}

// Every table this CPU runs; the baseline one always.
std::vector<const fast::Kernels*> tables() {
  std::vector<const fast::Kernels*> out;
  for (const char* isa : {"avx512f", "avx2", "baseline"})
    if (const fast::Kernels* k = fast::kernels_for(isa)) out.push_back(k);
  return out;
}

TEST(FastMath, PicksTheBestTableThisCpuRuns) {
  const std::vector<const fast::Kernels*> all = tables();
  ASSERT_FALSE(all.empty());
  EXPECT_STREQ(all.back()->isa, "baseline");
  EXPECT_EQ(&fast::kernels(), all.front());
  EXPECT_STREQ(fast::isa(), all.front()->isa);
  EXPECT_EQ(fast::kernels_for("sse9"), nullptr);
}

TEST(FastMath, ExpWithinTwoUlpOverItsWholeRange) {
  // Every 2e-5 from -87.3 to 88.7: 8.8 million values, each against the double exp.
  const float lo = -87.3f, hi = 88.7f;
  const std::size_t n = static_cast<std::size_t>((hi - lo) / 2e-5f);
  std::vector<float> x(n), y(n);
  std::vector<double> want(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = lo + static_cast<float>(i) * 2e-5f;
    want[i] = std::exp(static_cast<double>(x[i]));
  }
  for (const fast::Kernels* k : tables()) {
    k->exp(x.data(), static_cast<std::int64_t>(n), y.data());
    double worst = 0.0;
    float worst_x = 0.0f;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = rel_err(y[i], want[i]);
      if (e > worst) worst = e, worst_x = x[i];
    }
    EXPECT_LT(worst, 2.4e-7) << k->isa << " at x = " << worst_x;  // 2 ulp = 2.4e-7 relative
  }
  // The scalar entry point is the same function.
  for (float v : {-50.0f, -1.0f, -1e-3f, 0.5f, 3.0f, 60.0f})
    EXPECT_LT(rel_err(fast::exp(v), std::exp(static_cast<double>(v))), 2.4e-7) << v;
}

TEST(FastMath, ExpEdgeCases) {
  EXPECT_EQ(fast::exp(0.0f), 1.0f);
  EXPECT_EQ(fast::exp(-1e30f), 0.0f);  // the masked attention score
  EXPECT_EQ(fast::exp(-kInf), 0.0f);
  EXPECT_EQ(fast::exp(-87.5f), 0.0f);  // would be denormal: flushed
  EXPECT_EQ(fast::exp(-1000.0f), 0.0f);
  EXPECT_EQ(fast::exp(89.0f), kInf);
  EXPECT_EQ(fast::exp(1e30f), kInf);
  EXPECT_EQ(fast::exp(kInf), kInf);
  EXPECT_TRUE(std::isnan(fast::exp(std::numeric_limits<float>::quiet_NaN())));
  // Top of the range, where 2ⁿ needs n = 128: finite and accurate.
  const float top = 88.72f;
  EXPECT_TRUE(std::isfinite(fast::exp(top)));
  EXPECT_LT(rel_err(fast::exp(top), std::exp(static_cast<double>(top))), 2.4e-7);
  EXPECT_LT(rel_err(fast::exp(-87.3f), std::exp(-87.3)), 2.4e-7);
  // A mixed array (the vector path with its tail) gives the same as one value at a time.
  std::vector<float> x = {-1e30f, 1.0f,  kInf, -kInf, std::nanf(""), 88.72f, -3.0f,
                          0.0f,   2.0f,  5.0f, 7.0f,  -9.0f,         11.0f,  -13.f,
                          15.f,   -17.f, 19.f, 21.f,  1e-7f};
  for (const fast::Kernels* k : tables()) {
    std::vector<float> y(x.size());
    k->exp(x.data(), static_cast<std::int64_t>(x.size()), y.data());
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (std::isnan(x[i])) {
        EXPECT_TRUE(std::isnan(y[i])) << k->isa;
      } else if (std::isinf(y[i]) || y[i] == 0.0f) {
        EXPECT_EQ(y[i], fast::exp(x[i])) << k->isa << " " << i;
      } else {
        EXPECT_LT(rel_err(y[i], std::exp(static_cast<double>(x[i]))), 2.4e-7) << k->isa << " " << i;
      }
    }
  }
}

TEST(FastMath, SoftmaxRowsSumToOneAndMatchTheReference) {
  for (const fast::Kernels* k : tables()) {
    for (std::int64_t n : {1, 3, 15, 16, 17, 70, 141, 333}) {
      std::vector<float> row = random_values(static_cast<std::size_t>(n), -8.0f, 8.0f, 7 + n);
      std::vector<double> want(row.begin(), row.end());
      const double mx = *std::max_element(want.begin(), want.end());
      double s = 0.0;
      for (double& w : want) s += (w = std::exp(w - mx));
      k->softmax_row(row.data(), n);
      double sum = 0.0;
      for (std::int64_t j = 0; j < n; ++j) {
        sum += row[j];
        EXPECT_NEAR(row[j], want[j] / s, 1e-6 * (want[j] / s) + 1e-9) << k->isa << " " << n;
      }
      EXPECT_NEAR(sum, 1.0, 1e-6) << k->isa << " " << n;
    }
  }
}

TEST(FastMath, SoftmaxGivesMaskedScoresZeroAndAFullyMaskedRowUniform) {
  for (const fast::Kernels* k : tables()) {
    std::vector<float> row = random_values(37, -2.0f, 2.0f, 3);
    for (std::size_t j = 0; j < row.size(); j += 3) row[j] = -1e30f;
    k->softmax_row(row.data(), static_cast<std::int64_t>(row.size()));
    double sum = 0.0;
    for (std::size_t j = 0; j < row.size(); ++j) {
      if (j % 3 == 0) {
        EXPECT_EQ(row[j], 0.0f) << k->isa << " " << j;
      }
      EXPECT_GE(row[j], 0.0f);
      sum += row[j];
    }
    EXPECT_NEAR(sum, 1.0, 1e-6) << k->isa;
    std::vector<float> masked(21, -1e30f);
    k->softmax_row(masked.data(), 21);
    for (float v : masked) EXPECT_FLOAT_EQ(v, 1.0f / 21.0f) << k->isa;  // as torch::softmax
  }
}

TEST(FastMath, SoftmaxSumsInTheSameOrderOnEveryTable) {
  std::vector<float> base = random_values(141, -5.0f, 5.0f, 9);
  std::vector<float> first;
  for (const fast::Kernels* k : tables()) {
    std::vector<float> row = base;
    k->softmax_row(row.data(), 141);
    if (first.empty()) first = row;
    for (std::size_t j = 0; j < row.size(); ++j)  // FMA contraction may differ: a few ulp
      EXPECT_NEAR(row[j], first[j], 4e-7 * first[j]) << k->isa << " " << j;
  }
}

TEST(FastMath, SiluMulMatchesTheReferenceInPlace) {
  for (const fast::Kernels* k : tables()) {
    for (std::int64_t n : {5, 16, 344, 351}) {
      std::vector<float> gate = random_values(static_cast<std::size_t>(n), -12.0f, 12.0f, 11);
      std::vector<float> up = random_values(static_cast<std::size_t>(n), -3.0f, 3.0f, 12);
      gate[0] = -200.0f;  // exp(200) overflows: the result is still 0, not NaN
      gate[1] = 200.0f;
      std::vector<float> out = gate;
      k->silu_mul(out.data(), up.data(), n, out.data());  // in place over the gate
      for (std::int64_t i = 0; i < n; ++i) {
        const double g = gate[i], want = g / (1.0 + std::exp(-g)) * up[i];
        EXPECT_NEAR(out[i], want, 4e-7 * std::abs(want) + 1e-30) << k->isa << " " << n << " " << i;
      }
    }
  }
}

TEST(FastMath, GeluTanhMatchesTorch) {
  for (const fast::Kernels* k : tables()) {
    for (std::int64_t n : {7, 16, 192, 203}) {
      std::vector<float> x = random_values(static_cast<std::size_t>(n), -9.0f, 9.0f, 5);
      x[0] = -30.0f;
      x[1] = 30.0f;
      x[2] = 0.0f;
      x[3] = 1e-4f;
      torch::Tensor want = torch::gelu(torch::tensor(x), "tanh");
      k->gelu_tanh(x.data(), n);
      auto w = want.accessor<float, 1>();
      for (std::int64_t i = 0; i < n; ++i)
        EXPECT_NEAR(x[i], w[i], 1e-6 * std::abs(w[i]) + 1e-7) << k->isa << " " << n << " " << i;
    }
  }
}

TEST(FastMath, LayerNormRowsMatchTorch) {
  torch::manual_seed(0);
  for (const fast::Kernels* k : tables()) {
    for (std::int64_t dim : {8, 96, 100}) {
      const std::int64_t rows = 5;
      torch::Tensor x = torch::randn({rows, dim}) * 3 + 1;
      torch::Tensor w = torch::rand({dim}) + 0.5, b = torch::randn({dim});
      torch::Tensor want = torch::layer_norm(x, {dim}, w, b, 1e-5);
      torch::Tensor got = torch::empty_like(x);
      k->layer_norm_rows(x.data_ptr<float>(), rows, dim, w.data_ptr<float>(), b.data_ptr<float>(),
                         1e-5f, got.data_ptr<float>());
      EXPECT_LT((got - want).abs().max().item<double>(), 2e-6) << k->isa << " " << dim;
      // No affine parameters, in place.
      torch::Tensor plain = torch::layer_norm(x, {dim}, {}, {}, 1e-6);
      k->layer_norm_rows(x.data_ptr<float>(), rows, dim, nullptr, nullptr, 1e-6f,
                         x.data_ptr<float>());
      EXPECT_LT((x - plain).abs().max().item<double>(), 2e-6) << k->isa << " " << dim;
    }
  }
}

TEST(FastMath, RmsNormRowsMatchTheReference) {
  torch::manual_seed(1);
  for (const fast::Kernels* k : tables()) {
    for (std::int64_t dim : {16, 128, 131}) {
      torch::Tensor x = torch::randn({4, dim}), w = torch::rand({dim}) + 0.5;
      torch::Tensor want = x * torch::rsqrt(x.pow(2).mean(-1, true) + 1e-5) * w;
      torch::Tensor got = torch::empty_like(x);
      k->rms_norm_rows(x.data_ptr<float>(), 4, dim, w.data_ptr<float>(), 1e-5f,
                       got.data_ptr<float>());
      EXPECT_LT((got - want).abs().max().item<double>(), 2e-6) << k->isa << " " << dim;
    }
  }
}

}  // namespace
}  // namespace vla::nn
