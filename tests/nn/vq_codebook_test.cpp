// VqCodebook: nearest-code assignment, the straight-through gradient, the EMA update formula,
// dead-code restarts and the usage statistics (vq_codebook.h).
#include "vla/nn/vq_codebook.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "vla/core/error.h"

namespace vla::nn {
namespace {

// Sets the codes (and, with EMA, m_k = e_k, N_k = 1 as at construction) to `codes` [K, D].
void vq_set_codes(VqCodebook& vq, const torch::Tensor& codes) {
  torch::NoGradGuard no_grad;
  auto buffers = vq->named_buffers();
  vq->codes().copy_(codes);
  if (auto* sum = buffers.find("ema_embed_sum")) sum->copy_(codes);
  if (auto* size = buffers.find("ema_cluster_size")) size->fill_(1.0);
}

TEST(VqCodebook, NearestCodeMatchesBruteForceDistances) {
  VqCodebookOptions o;
  o.num_codes = 16;
  o.code_dim = 4;
  o.seed = 3;
  VqCodebook vq(o);
  vq->eval();
  torch::manual_seed(0);
  torch::Tensor z = torch::randn({64, 4});
  VqOutput out = vq->forward(z);
  ASSERT_EQ(out.indices.sizes(), (torch::IntArrayRef{64}));
  torch::Tensor codes = vq->codes();
  for (std::int64_t n = 0; n < 64; ++n) {
    std::int64_t best = 0;
    double best_d = 1e30;
    for (std::int64_t k = 0; k < 16; ++k) {
      const double d = (z[n] - codes[k]).pow(2).sum().item<double>();
      if (d < best_d) best_d = d, best = k;
    }
    const std::int64_t got = out.indices[n].item<std::int64_t>();
    EXPECT_EQ(got, best) << "row " << n;
    EXPECT_TRUE(torch::allclose(out.quantized[n], codes[got]));
  }
  EXPECT_TRUE(torch::equal(vq->lookup(out.indices), codes.index_select(0, out.indices)));
  EXPECT_EQ(vq->lookup(out.indices.reshape({8, 8})).sizes(), (torch::IntArrayRef{8, 8, 4}));
  EXPECT_THROW(vq->lookup(torch::full({1}, 16, torch::kLong)), vla::Error);
  EXPECT_THROW(vq->forward(torch::randn({3, 5})), vla::Error);
  // Losses: codebook = mean ||z − q||², commitment = β times it (same value, other gradient).
  const double mse = (z - out.quantized).pow(2).mean().item<double>();
  EXPECT_NEAR(out.codebook_loss.item<double>(), mse, 1e-5);
  EXPECT_NEAR(out.commitment_loss.item<double>(), 0.25 * mse, 1e-5);
}

TEST(VqCodebook, StraightThroughGradientReachesTheLatents) {
  for (bool ema : {true, false}) {
    VqCodebookOptions o;
    o.num_codes = 8;
    o.code_dim = 3;
    o.ema = ema;
    VqCodebook vq(o);
    torch::manual_seed(1);
    torch::Tensor z = torch::randn({10, 3}, torch::requires_grad());
    torch::Tensor w = torch::randn({10, 3});
    VqOutput out = vq->forward(z);
    out.quantized.retain_grad();
    (out.quantized * w).sum().backward();
    EXPECT_TRUE(torch::allclose(z.grad(), w)) << "ema " << ema;
    EXPECT_TRUE(torch::allclose(z.grad(), out.quantized.grad())) << "ema " << ema;
    // Only without EMA does the codebook loss move the codes by gradient.
    EXPECT_EQ(out.codebook_loss.requires_grad(), !ema);
    if (!ema) {
      out.codebook_loss.backward();
      EXPECT_GT(vq->codes().grad().abs().sum().item<double>(), 0.0);
    }
  }
}

TEST(VqCodebook, EmaUpdateMovesACodeTowardsTheMeanOfItsVectors) {
  VqCodebookOptions o;
  o.num_codes = 2;
  o.code_dim = 2;
  o.ema_decay = 0.5;
  o.ema_epsilon = 0.0;
  o.restart_dead_codes = false;
  VqCodebook vq(o);
  vq_set_codes(vq, torch::tensor({0.0f, 0.0f, 10.0f, 10.0f}).reshape({2, 2}));
  torch::Tensor z = torch::tensor({1.0f, 0.0f, 0.0f, 1.0f}).reshape({2, 2});  // mean (0.5, 0.5)
  vq->train();
  VqOutput out = vq->forward(z);
  EXPECT_EQ(out.indices[0].item<std::int64_t>(), 0);
  EXPECT_EQ(out.indices[1].item<std::int64_t>(), 0);
  // N = 0.5·1 + 0.5·2 = 1.5, m = 0.5·(0,0) + 0.5·(1,1) = (0.5, 0.5), e = m / N = (1/3, 1/3);
  // code 1 (unused): N = 0.5, m = (5, 5), e stays (10, 10).
  torch::Tensor codes = vq->codes();
  EXPECT_NEAR(codes[0][0].item<double>(), 1.0 / 3.0, 1e-6);
  EXPECT_NEAR(codes[0][1].item<double>(), 1.0 / 3.0, 1e-6);
  EXPECT_NEAR(codes[1][0].item<double>(), 10.0, 1e-5);
  // Second update: N = 0.75 + 1 = 1.75, m = (0.25 + 0.5) → e = 0.75 / 1.75 = 3/7, closer to 0.5.
  vq->forward(z);
  EXPECT_NEAR(vq->codes()[0][1].item<double>(), 3.0 / 7.0, 1e-6);
  // Eval mode changes nothing.
  vq->eval();
  vq->forward(z);
  EXPECT_NEAR(vq->codes()[0][1].item<double>(), 3.0 / 7.0, 1e-6);

  // Laplace smoothing: Ñ_0 = (N_0 + ε) / (ΣN + Kε) · ΣN with N = (1.5, 0.5).
  o.ema_epsilon = 0.1;
  VqCodebook smoothed(o);
  vq_set_codes(smoothed, torch::tensor({0.0f, 0.0f, 10.0f, 10.0f}).reshape({2, 2}));
  smoothed->train();
  smoothed->forward(z);
  const double n0 = (1.5 + 0.1) / (2.0 + 0.2) * 2.0;
  EXPECT_NEAR(smoothed->codes()[0][0].item<double>(), 0.5 / n0, 1e-6);
}

TEST(VqCodebook, DeadCodesAreRestartedFromTheBatch) {
  VqCodebookOptions o;
  o.num_codes = 8;
  o.code_dim = 4;
  o.ema = false;  // so the used code keeps its value and only restarts change codes
  o.dead_after = 2;
  o.restart_dead_codes = false;
  o.seed = 5;
  VqCodebook kept(o);
  o.restart_dead_codes = true;
  VqCodebook restarted(o);
  ASSERT_TRUE(torch::equal(kept->codes(), restarted->codes()));
  torch::Tensor before = restarted->codes().detach().clone();
  // Every vector sits next to code 0, so codes 1..7 are never used.
  torch::manual_seed(2);
  torch::Tensor z = before[0].unsqueeze(0) + 1e-3 * torch::randn({16, 4});
  kept->train();
  restarted->train();
  VqOutput a = restarted->forward(z);
  kept->forward(z);
  EXPECT_EQ(a.restarted, 0);  // unused once: not dead yet
  VqOutput b = restarted->forward(z);
  kept->forward(z);
  EXPECT_EQ(kept->dead_code_count(), 7);
  EXPECT_EQ(b.restarted, 7);
  EXPECT_EQ(restarted->dead_code_count(), 0);
  torch::Tensor after = restarted->codes().detach();
  EXPECT_TRUE(torch::equal(after[0], before[0]));
  for (std::int64_t k = 1; k < 8; ++k) {
    // Each restarted code is one of the batch's vectors.
    torch::Tensor d = (z - after[k].unsqueeze(0)).abs().sum(1);
    EXPECT_EQ(d.min().item<double>(), 0.0) << "code " << k;
  }
  // Distinct vectors (8 dead codes ≤ 16 rows would be drawn without replacement).
  EXPECT_EQ(std::get<0>(at::_unique(after.sum(1))).numel(), 8);
}

TEST(VqCodebook, PerplexityOfUniformAndSingleCodeHistograms) {
  EXPECT_NEAR(code_perplexity(torch::ones({16})), 16.0, 1e-9);
  EXPECT_NEAR(code_perplexity(torch::tensor({0.0, 5.0, 0.0, 0.0})), 1.0, 1e-12);
  EXPECT_NEAR(code_perplexity(torch::tensor({3.0, 3.0, 0.0, 0.0})), 2.0, 1e-9);
  EXPECT_EQ(code_perplexity(torch::zeros({4})), 0.0);
  VqCodebookOptions o;
  o.num_codes = 4;
  o.code_dim = 2;
  VqCodebook vq(o);
  vq->eval();
  // Batches that each use one code, different ones: per batch 1, accumulated 4.
  torch::Tensor codes = vq->codes().detach().clone();
  for (std::int64_t k = 0; k < 4; ++k) {
    VqOutput out = vq->forward(codes[k].unsqueeze(0).repeat({5, 1}));
    EXPECT_NEAR(out.perplexity, 1.0, 1e-9);
  }
  EXPECT_NEAR(vq->accumulated_perplexity(), 4.0, 1e-6);
  EXPECT_EQ(vq->usage_counts().sum().item<double>(), 20.0);
  vq->reset_usage();
  EXPECT_EQ(vq->accumulated_perplexity(), 0.0);
}

TEST(VqCodebook, OptionsAreValidated) {
  VqCodebookOptions o;
  o.num_codes = 0;
  EXPECT_THROW(VqCodebook{o}, vla::Error);
  o = {};
  o.ema_decay = 1.0;
  EXPECT_THROW(VqCodebook{o}, vla::Error);
  o = {};
  o.dead_after = 0;
  EXPECT_THROW(VqCodebook{o}, vla::Error);
}

}  // namespace
}  // namespace vla::nn
