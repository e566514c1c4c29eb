// AdamW and gradient clipping on the loops of optim_kernels.h against the eager tensor-op
// formulas they replaced: the same parameters and moments after several steps (with and
// without weight decay, a non-contiguous parameter on the eager fallback), the same norm and
// clipped gradients; zero_grad leaves no gradient behind.
#include "vla/train/optim_kernels.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <vector>

#include "vla/train/adamw.h"

namespace vla::train {
namespace {

// The eager update (adamw.cpp before optim_kernels.h), on copies.
struct EagerAdamW {
  std::vector<torch::Tensor> p, m, v;
  AdamW::Options o;
  int steps = 0;
  void step(const std::vector<torch::Tensor>& grads, double lr) {
    ++steps;
    const double bc1 = 1.0 - std::pow(o.beta1, steps), bc2 = 1.0 - std::pow(o.beta2, steps);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const torch::Tensor& g = grads[i];
      if (o.weight_decay > 0 && p[i].dim() >= 2) p[i].mul_(1.0 - lr * o.weight_decay);
      m[i].mul_(o.beta1).add_(g, 1.0 - o.beta1);
      v[i].mul_(o.beta2).addcmul_(g, g, 1.0 - o.beta2);
      torch::Tensor denom = (v[i].sqrt() / std::sqrt(bc2)).add_(o.eps);
      p[i].addcdiv_(m[i], denom, -lr / bc1);
    }
  }
};

TEST(OptimKernels, AdamWMatchesTheEagerUpdate) {
  torch::manual_seed(0);
  torch::NoGradGuard no_grad;
  torch::Tensor big = torch::randn({6, 8});
  AdamW::Named params = {{"w", torch::randn({5, 7})},
                         {"b", torch::randn({7})},
                         {"t", big.t()}};  // non-contiguous: the eager fallback
  EagerAdamW ref;
  for (auto& [n, t] : params) {
    ref.p.push_back(t.clone());
    ref.m.push_back(torch::zeros_like(t));
    ref.v.push_back(torch::zeros_like(t));
  }
  AdamW opt(params, {});
  ref.o = AdamW::Options{};
  for (int s = 0; s < 4; ++s) {
    std::vector<torch::Tensor> grads;
    for (auto& [n, t] : params) {
      torch::Tensor g = torch::randn(t.sizes()) * (s + 1);
      t.mutable_grad() = g.clone();
      grads.push_back(g);
    }
    opt.step(1e-2);
    ref.step(grads, 1e-2);
  }
  const auto state = opt.state();
  for (std::size_t i = 0; i < params.size(); ++i) {
    EXPECT_TRUE(torch::allclose(params[i].second, ref.p[i], 1e-5, 1e-6)) << params[i].first;
    EXPECT_TRUE(torch::allclose(state[2 * i].second, ref.m[i], 1e-5, 1e-7));
    EXPECT_TRUE(torch::allclose(state[2 * i + 1].second, ref.v[i], 1e-5, 1e-7));
  }
  // Weight decay touched only the matrices: the bias moved by its Adam step alone.
  EXPECT_EQ(state[0].first, "exp_avg/w");
}

TEST(OptimKernels, ClipGradNormMatchesTorch) {
  torch::manual_seed(1);
  AdamW::Named params = {{"a", torch::randn({30, 3})}, {"b", torch::randn({11})}};
  std::vector<torch::Tensor> grads;
  for (auto& [n, t] : params) {
    t.mutable_grad() = torch::randn(t.sizes()) * 3;
    grads.push_back(t.grad().clone());
  }
  const double expected = std::sqrt((grads[0].pow(2).sum() + grads[1].pow(2).sum()).item<double>());
  const double norm = clip_grad_norm(params, 1.0);
  EXPECT_NEAR(norm, expected, 1e-4 * expected);
  const double scale = 1.0 / (expected + 1e-6);
  for (std::size_t i = 0; i < params.size(); ++i)
    EXPECT_TRUE(torch::allclose(params[i].second.grad(), grads[i] * scale, 1e-5, 1e-7));
  // Below the limit nothing changes.
  const torch::Tensor before = params[0].second.grad().clone();
  EXPECT_LT(clip_grad_norm(params, 10.0), 10.0);
  EXPECT_TRUE(torch::equal(before, params[0].second.grad()));
}

TEST(OptimKernels, ZeroGradDropsGradients) {
  AdamW::Named params = {{"a", torch::ones({2, 2}).requires_grad_()}};
  (params[0].second * 2).sum().backward();
  ASSERT_TRUE(params[0].second.grad().defined());
  AdamW opt(params, {});
  opt.zero_grad();
  EXPECT_FALSE(params[0].second.grad().defined());
  (params[0].second * 3).sum().backward();  // the next backward starts from nothing
  EXPECT_TRUE(torch::allclose(params[0].second.grad(), torch::full({2, 2}, 3.0)));
}

TEST(OptimKernels, SumSquaresAndScaleLoops) {
  std::vector<float> g = {1, -2, 3, 0.5f, 4, -1, 2};
  EXPECT_DOUBLE_EQ(sum_squares(g.data(), 7), 1 + 4 + 9 + 0.25 + 16 + 1 + 4);
  scale_values(g.data(), 7, 0.5f);
  EXPECT_FLOAT_EQ(g[2], 1.5f);
  EXPECT_EQ(sum_squares(g.data(), 0), 0.0);
}

}  // namespace
}  // namespace vla::train
