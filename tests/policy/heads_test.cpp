// The heads on a bimodal task: the same observation is followed by chunk +0.8 (30 %) or −0.8
// (70 %). Diffusion and flow must reproduce both modes, the token head the bin histogram, and a
// plain MSE regressor collapses to the mean — the reason the generative heads exist.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "test_util.h"
#include "vla/core/error.h"
#include "vla/policy/heads/diffusion_head.h"
#include "vla/policy/heads/flow_head.h"
#include "vla/policy/heads/token_head.h"

namespace vla::policy {
namespace {

using testing::fixed_context;
using testing::tiny_backbone;
using testing::validation_error;

constexpr std::int64_t kH = 4, kD = 2;
constexpr double kMode = 0.8, kUpShare = 0.3;

// [B, H, D]: every entry of a chunk sits at the chunk's mode plus a little noise.
torch::Tensor bimodal_batch(std::int64_t b) {
  torch::Tensor up = torch::rand({b, 1, 1}) < kUpShare;
  torch::Tensor centre =
      torch::where(up, torch::full({b, 1, 1}, kMode), torch::full({b, 1, 1}, -kMode));
  return centre + 0.03 * torch::randn({b, kH, kD});
}

// Share of sampled chunks whose mean lies within 0.25 of +mode and of −mode.
std::pair<double, double> mode_shares(const torch::Tensor& samples) {
  torch::Tensor m = samples.mean({1, 2});
  return {((m - kMode).abs() < 0.25).to(torch::kFloat).mean().item<double>(),
          ((m + kMode).abs() < 0.25).to(torch::kFloat).mean().item<double>()};
}

ExpertConfig tiny_expert() {
  ExpertConfig e;
  e.hidden_size = 32;
  e.intermediate_size = 64;
  return e;
}

// Copies every parameter of `from` into the same-named parameter of `to` (same architecture).
void copy_parameters(torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard g;
  auto src = from.named_parameters();
  for (auto& p : to.named_parameters()) p.value().copy_(src[p.key()]);
}

TEST(FlowHead, ReproducesBothModes) {
  torch::manual_seed(10);
  nn::LlamaForCausalLM lm(tiny_backbone());
  HeadContext ctx = fixed_context(lm);
  FlowMatchingHead head(FlowConfig{}, tiny_expert(), lm->config(), kH, kD);
  HeadContext batch = ctx.expand(256);
  testing::train(head, 500, 3e-3, [&](int) { return head.loss(batch, bimodal_batch(256)); });
  head.eval();
  torch::NoGradGuard g;
  auto gen = at::detail::createCPUGenerator(1);
  auto [up, down] = mode_shares(head.sample(ctx, 1000, gen));
  EXPECT_NEAR(up, kUpShare, 0.1);
  EXPECT_NEAR(down, 1 - kUpShare, 0.1);
}

TEST(FlowHead, TimeDistributionEmphasisesNoise) {
  nn::LlamaForCausalLM lm(tiny_backbone());
  FlowMatchingHead head(FlowConfig{}, tiny_expert(), lm->config(), kH, kD);
  torch::manual_seed(3);
  torch::Tensor tau = head.sample_time(20000);
  EXPECT_GE(tau.min().item<double>(), 0.0);
  EXPECT_LE(tau.max().item<double>(), 0.999);
  // τ = s(1 − x), x ~ Beta(1.5, 1): P(τ < 0.5) = 1 − 0.5^1.5 ≈ 0.65 (noisy half favoured).
  EXPECT_NEAR((tau < 0.5).to(torch::kFloat).mean().item<double>(), 1 - std::pow(0.5 / 0.999, 1.5),
              0.02);
}

// Both loss weightings (docs/training.md: min_snr, snr_clamp) keep both modes.
TEST(DiffusionHead, ReproducesBothModesWithDdimAndDdpm) {
  for (const std::string weighting : {"min_snr", "snr_clamp"}) {
    SCOPED_TRACE(weighting);
    torch::manual_seed(11);
    nn::LlamaForCausalLM lm(tiny_backbone());
    HeadContext ctx = fixed_context(lm);
    DiffusionConfig cfg;
    cfg.train_steps = 100;
    cfg.sample_steps = 20;
    cfg.loss_weight = weighting;
    DiffusionHead head(cfg, tiny_expert(), lm->config(), kH, kD);
    HeadContext batch = ctx.expand(256);
    testing::train(head, 500, 3e-3, [&](int) { return head.loss(batch, bimodal_batch(256)); });
    head.eval();
    torch::NoGradGuard g;
    auto gen = at::detail::createCPUGenerator(2);
    torch::Tensor s = head.sample(ctx, 1000, gen);
    auto [up, down] = mode_shares(s);
    EXPECT_NEAR(up, kUpShare, 0.1) << s.mean({1, 2}).slice(0, 0, 20);
    EXPECT_NEAR(down, 1 - kUpShare, 0.1);
    cfg.sampler = "ddpm";
    DiffusionHead ancestral(cfg, tiny_expert(), lm->config(), kH, kD);
    copy_parameters(head, ancestral);
    auto [up2, down2] = mode_shares(ancestral.sample(ctx, 500, gen));
    EXPECT_NEAR(up2, kUpShare, 0.1);
    EXPECT_NEAR(down2, 1 - kUpShare, 0.1);
  }
  DiffusionConfig bad;
  bad.loss_weight = "snr";
  EXPECT_NE(validation_error(bad).find("policy.diffusion.loss_weight"), std::string::npos)
      << validation_error(bad);
}

// noise_scale is the samplers' temperature: at 0 every sample starts from ε = 0 and the
// generator no longer matters; at 1 the samples spread. Out-of-range values are config errors.
TEST(FlowAndDiffusionHeads, NoiseScaleZeroMakesSamplingDeterministic) {
  torch::manual_seed(12);
  nn::LlamaForCausalLM lm(tiny_backbone());
  HeadContext ctx = fixed_context(lm);
  torch::NoGradGuard g;
  auto spread = [&](ActionHead& head) {
    auto gen = at::detail::createCPUGenerator(3);
    return head.sample(ctx, 64, gen).std(0).max().item<double>();
  };
  FlowConfig flow;
  DiffusionConfig diffusion;
  FlowMatchingHead f1(flow, tiny_expert(), lm->config(), kH, kD);
  DiffusionHead d1(diffusion, tiny_expert(), lm->config(), kH, kD);
  flow.noise_scale = 0.0;
  diffusion.noise_scale = 0.0;
  FlowMatchingHead f0(flow, tiny_expert(), lm->config(), kH, kD);
  DiffusionHead d0(diffusion, tiny_expert(), lm->config(), kH, kD);
  for (auto [to, from] :
       {std::pair<torch::nn::Module*, torch::nn::Module*>{&f0, &f1}, {&d0, &d1}}) {
    auto src = from->named_parameters();
    for (auto& p : to->named_parameters()) p.value().copy_(src[p.key()]);
  }
  // An untrained diffusion expert predicts nearly the same x̂_0 for any x_t: its spread is small
  // but far from the zero-noise one's.
  EXPECT_GT(spread(f1), 0.05);
  EXPECT_LT(spread(f0), 1e-7);
  EXPECT_GT(spread(d1), 1e-4);
  EXPECT_LT(spread(d0), 1e-7);
  flow.noise_scale = -0.5;
  EXPECT_NE(validation_error(flow).find("policy.flow.noise_scale"), std::string::npos);
  diffusion.noise_scale = 11.0;
  EXPECT_NE(validation_error(diffusion).find("policy.diffusion.noise_scale"), std::string::npos);
}

TEST(DiffusionHead, SchedulesEndNearNoise) {
  for (const char* s : {"cosine", "linear"}) {
    DiffusionConfig c;
    c.schedule = s;
    c.train_steps = 100;
    torch::Tensor abar = diffusion_alphas_cumprod(c);
    EXPECT_GT(abar[0].item<double>(), 0.97) << s;
    EXPECT_LT(abar[99].item<double>(), 0.01) << s;
    EXPECT_TRUE((abar.slice(0, 1) < abar.slice(0, 0, 99)).all().item<bool>()) << s;
  }
}

TEST(TokenHead, ReproducesTheBinHistogram) {
  torch::manual_seed(12);
  nn::LlamaForCausalLM lm(tiny_backbone());
  HeadContext ctx = fixed_context(lm);
  TokenConfig cfg;
  cfg.bins = 16;
  TokenHead head(cfg, lm->config(), 2, 1);  // 2 tokens per chunk: the second must follow the first
  HeadContext batch = ctx.expand(128);
  auto data = [&](std::int64_t b) {
    return bimodal_batch(b).narrow(1, 0, 2).narrow(2, 0, 1).contiguous();
  };
  testing::train(head, 300, 3e-3, [&](int) { return head.loss(batch, data(128)); });
  head.eval();
  torch::NoGradGuard g;
  auto gen = at::detail::createCPUGenerator(3);
  torch::Tensor samples = head.sample(ctx, 2000, gen);
  torch::Tensor truth = data(20000);
  auto hist = [&](const torch::Tensor& a) {
    return torch::bincount(head.tokenize(a).flatten(), {}, 16).to(torch::kFloat) / a.numel();
  };
  const double tv = 0.5 * (hist(samples) - hist(truth)).abs().sum().item<double>();
  EXPECT_LT(tv, 0.1) << "sampled " << hist(samples) << " truth " << hist(truth);
  // Both tokens of a chunk come from the same mode (the head is autoregressive, not per-token).
  torch::Tensor same = (samples.select(1, 0).sign() == samples.select(1, 1).sign());
  EXPECT_GT(same.to(torch::kFloat).mean().item<double>(), 0.9);
}

// first_step_weight w makes the loss the weighted mean (w·A + B) / (w·D + N − D) of the
// per-token cross-entropies (A: sum over the first step's D tokens, B: the rest). Two weights
// fix A and B; a third must then agree, and w = 1 must be the plain mean.
TEST(TokenHead, FirstStepWeightIsAWeightedMean) {
  torch::manual_seed(14);
  nn::LlamaForCausalLM lm(tiny_backbone());
  HeadContext ctx = fixed_context(lm).expand(8);
  torch::Tensor actions = bimodal_batch(8).narrow(1, 0, 2).narrow(2, 0, 1).contiguous();
  TokenHead reference(TokenConfig{}, lm->config(), 2, 1);  // N = 2 tokens, D = 1
  auto loss_with = [&](double w) {
    TokenConfig cfg;
    cfg.first_step_weight = w;
    TokenHead head(cfg, lm->config(), 2, 1);
    copy_parameters(reference, head);
    head.eval();
    torch::NoGradGuard g;
    return head.loss(ctx, actions).item<double>();
  };
  const double l1 = loss_with(1.0), l3 = loss_with(3.0), l9 = loss_with(9.0);
  EXPECT_NEAR(loss_with(1.0 + 1e-9), l1, 1e-5);  // the weighted path at w = 1
  const double a = (4 * l3 - 2 * l1) / 2, b = 2 * l1 - a;
  EXPECT_NEAR(l9, (9 * a + b) / 10, 1e-4);
  EXPECT_GT(std::abs(l3 - l1), 1e-4);  // the weight changes the loss
  TokenConfig bad;
  bad.first_step_weight = 0;
  EXPECT_NE(validation_error(bad).find("policy.token.first_step_weight"), std::string::npos)
      << validation_error(bad);
}

TEST(TokenHead, BinsAndQuantizationError) {
  nn::LlamaForCausalLM lm(tiny_backbone());
  TokenHead head(TokenConfig{}, lm->config(), 16, 7);
  torch::Tensor a = torch::linspace(-1.2, 1.2, 1001);
  torch::Tensor bins = head.tokenize(a);
  EXPECT_EQ(bins.min().item<std::int64_t>(), 0);
  EXPECT_EQ(bins.max().item<std::int64_t>(), 255);
  auto [max_err, mean_err] = head.quantization_error(torch::linspace(-1, 1, 10001));
  EXPECT_LE(max_err, 1.0 / 256 + 1e-6);
  EXPECT_GT(max_err, 0.9 / 256);
  EXPECT_NEAR(mean_err, 0.5 / 256, 0.1 / 256);
  EXPECT_NEAR(head.detokenize(torch::tensor({0L})).item<double>(), -1 + 1.0 / 256, 1e-6);
}

TEST(MseRegressor, CollapsesToTheMean) {
  torch::manual_seed(13);
  nn::LlamaForCausalLM lm(tiny_backbone());
  HeadContext ctx = fixed_context(lm);
  torch::nn::Sequential reg(torch::nn::Linear(32, 64), torch::nn::ReLU(),
                            torch::nn::Linear(64, kH * kD));
  torch::Tensor feat = ctx.prefix.mean(1).detach().expand({128, -1});
  testing::train(*reg, 300, 3e-3, [&](int) {
    return torch::mse_loss(reg->forward(feat).view({128, kH, kD}), bimodal_batch(128));
  });
  torch::NoGradGuard g;
  torch::Tensor pred = reg->forward(feat).view({128, kH, kD});
  auto [up, down] = mode_shares(pred);
  const double mean = kUpShare * kMode - (1 - kUpShare) * kMode;  // −0.32
  EXPECT_NEAR(pred.mean().item<double>(), mean, 0.1);
  EXPECT_EQ(up + down, 0.0);  // no prediction lands on either mode
}

}  // namespace
}  // namespace vla::policy
