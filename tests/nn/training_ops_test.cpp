// The fused training ops (training_ops.h) against the eager modules they replace in training:
// the same outputs and the same gradients (inputs, cached keys/values, every parameter) within
// float rounding, with the switch off (eager) and on (fused) on the very same module.
#include "vla/nn/training_ops.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <functional>
#include <string>
#include <vector>

#include "vla/nn/attention_mask.h"
#include "vla/nn/llama.h"
#include "vla/nn/vit.h"

namespace vla::nn {
namespace {

// Restores the process-wide switch whatever a test does.
struct FusedSwitch {
  ~FusedSwitch() { set_fused_training(true); }
};

struct PathRun {
  torch::Tensor out;
  std::vector<torch::Tensor> grads;  // inputs first, then parameters in order
};

// One forward + backward of f() with the switch `fused`; the loss weights every output value
// differently so each gradient entry matters.
PathRun run(bool fused, torch::nn::Module& m, const std::vector<torch::Tensor>& inputs,
            const std::function<torch::Tensor()>& f) {
  set_fused_training(fused);
  for (auto& p : m.parameters()) p.mutable_grad().reset();
  for (const auto& x : inputs) x.mutable_grad().reset();
  PathRun r;
  r.out = f();
  torch::manual_seed(99);
  torch::Tensor w = torch::randn(r.out.sizes());
  (r.out * w).sum().backward();
  for (const auto& x : inputs) r.grads.push_back(x.grad().clone());
  for (auto& p : m.parameters()) {
    r.grads.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
  }
  r.out = r.out.detach();
  return r;
}

void expect_same(const PathRun& eager, const PathRun& fused, double tol) {
  EXPECT_TRUE(torch::allclose(eager.out, fused.out, tol, tol))
      << "output max diff " << (eager.out - fused.out).abs().max().item<double>();
  ASSERT_EQ(eager.grads.size(), fused.grads.size());
  for (std::size_t i = 0; i < eager.grads.size(); ++i) {
    const double scale = std::max(1.0, eager.grads[i].abs().max().item<double>());
    EXPECT_TRUE(torch::allclose(eager.grads[i], fused.grads[i], tol, tol * scale))
        << "gradient " << i << " max diff "
        << (eager.grads[i] - fused.grads[i]).abs().max().item<double>();
  }
}

AttentionOptions llama_attention() {
  AttentionOptions a;
  a.hidden_size = 32;
  a.num_heads = 4;
  a.num_kv_heads = 2;
  a.use_rope = true;
  return a;
}

TEST(TrainingOps, GroupedAttentionWithRopePastAndMaskMatchesEager) {
  FusedSwitch restore;
  torch::manual_seed(0);
  Attention attn(llama_attention());
  const std::int64_t b = 3, t = 5, s = 4, dh = 8;
  torch::Tensor x = torch::randn({b, t, 32}).requires_grad_();
  LayerKV past{torch::randn({b, 2, s, dh}).requires_grad_(),
               torch::randn({b, 2, s, dh}).requires_grad_()};
  torch::Tensor pos = (torch::arange(t, torch::kLong) + s).unsqueeze(0).repeat({b, 1});
  // Prefix padding in row 1 and a fully masked query row in row 2 (uniform weights, no NaN).
  torch::Tensor valid = torch::ones({b, s}, torch::kBool);
  valid[1][3] = false;
  torch::Tensor mask = suffix_mask(valid, t, /*causal=*/true).clone();
  mask[2][1].fill_(false);
  auto f = [&] {
    LayerKV present;
    torch::Tensor y = attn->forward(x, pos, &past, mask, &present);
    // The present keys/values carry gradient too (the expert reads the backbone's).
    return torch::cat({y.flatten(), present.key.flatten(), present.value.flatten()});
  };
  const PathRun eager = run(false, *attn, {x, past.key, past.value}, f);
  const PathRun fused = run(true, *attn, {x, past.key, past.value}, f);
  EXPECT_TRUE(torch::isfinite(fused.out).all().item<bool>());
  expect_same(eager, fused, 2e-5);
}

TEST(TrainingOps, ProjectKvMatchesForwardsPresentCache) {
  FusedSwitch restore;
  torch::manual_seed(6);
  Attention attn(llama_attention());
  torch::Tensor x = torch::randn({2, 5, 32}).requires_grad_();
  torch::Tensor pos = torch::arange(5, torch::kLong).unsqueeze(0).repeat({2, 1});
  auto f_forward = [&] {
    LayerKV present;
    attn->forward(x, pos, nullptr, {}, &present);
    return torch::cat({present.key.flatten(), present.value.flatten()});
  };
  auto f_kv = [&] {
    LayerKV kv = attn->project_kv(x, pos, nullptr);
    return torch::cat({kv.key.flatten(), kv.value.flatten()});
  };
  const PathRun eager = run(false, *attn, {x}, f_forward);
  expect_same(eager, run(false, *attn, {x}, f_kv), 1e-6);
  expect_same(eager, run(true, *attn, {x}, f_kv), 2e-5);
}

TEST(TrainingOps, VitAttentionWithBiasesMatchesEager) {
  FusedSwitch restore;
  torch::manual_seed(1);
  AttentionOptions a;
  a.hidden_size = 24;
  a.num_heads = 3;
  a.num_kv_heads = 3;
  a.use_rope = false;
  a.bias = true;
  Attention attn(a);
  torch::Tensor x = torch::randn({2, 7, 24}).requires_grad_();
  auto f = [&] { return attn->forward(x, {}, nullptr, {}, nullptr); };
  expect_same(run(false, *attn, {x}, f), run(true, *attn, {x}, f), 2e-5);
}

TEST(TrainingOps, DecoderLayerMatchesEager) {
  FusedSwitch restore;
  torch::manual_seed(2);
  DecoderLayer layer(llama_attention(), 44, 1e-5);
  torch::Tensor x = torch::randn({2, 6, 32}).requires_grad_();
  torch::Tensor pos = torch::arange(6, torch::kLong).unsqueeze(0);  // shared by the batch
  torch::Tensor mask = causal_mask(6);
  auto f = [&] { return layer->forward(x, pos, nullptr, mask, nullptr); };
  expect_same(run(false, *layer, {x}, f), run(true, *layer, {x}, f), 2e-5);
}

TEST(TrainingOps, VitEncoderTrainingMatchesEager) {
  FusedSwitch restore;
  torch::manual_seed(3);
  VitConfig c;
  c.image_size = 16;
  c.patch_size = 4;
  c.hidden_size = 32;
  c.num_layers = 2;
  c.num_heads = 4;
  c.intermediate_size = 48;
  VitEncoder vit(c);
  torch::Tensor images = torch::rand({2, 3, 16, 16});
  auto f = [&] { return vit->forward(images); };
  expect_same(run(false, *vit, {}, f), run(true, *vit, {}, f), 2e-5);
}

TEST(TrainingOps, OpsMatchTheirEagerFormulas) {
  FusedSwitch restore;
  torch::manual_seed(4);
  torch::Tensor x = torch::randn({5, 3, 40}).requires_grad_();
  torch::Tensor w = (torch::rand({40}) + 0.5).requires_grad_();
  torch::Tensor gy = torch::randn({5, 3, 40});
  torch::Tensor ref = x * torch::rsqrt(x.pow(2).mean(-1, true) + 1e-6) * w;
  auto gref = torch::autograd::grad({ref}, {x, w}, {gy});
  torch::Tensor y = rms_norm_fused(x, w, 1e-6);
  auto gy_f = torch::autograd::grad({y}, {x, w}, {gy});
  EXPECT_TRUE(torch::allclose(ref, y, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(gref[0], gy_f[0], 1e-4, 1e-5));
  EXPECT_TRUE(torch::allclose(gref[1], gy_f[1], 1e-4, 1e-5));
  EXPECT_NE(y.grad_fn()->name().find("RmsNormFn"), std::string::npos) << y.grad_fn()->name();

  torch::Tensor gu = (torch::randn({4, 2, 2 * 19}) * 4).requires_grad_();  // large |gate| too
  torch::Tensor g2 = torch::randn({4, 2, 19});
  torch::Tensor sref = torch::silu(gu.narrow(-1, 0, 19)) * gu.narrow(-1, 19, 19);
  torch::Tensor s = swiglu_fused(gu);
  EXPECT_TRUE(torch::allclose(sref, s, 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(torch::autograd::grad({sref}, {gu}, {g2})[0],
                              torch::autograd::grad({s}, {gu}, {g2})[0], 1e-4, 1e-5));
}

TEST(TrainingOps, SwitchOffOrNoGradKeepsEagerOps) {
  FusedSwitch restore;
  torch::manual_seed(5);
  RMSNorm norm(16, 1e-5);
  torch::Tensor x = torch::randn({2, 16}).requires_grad_();
  set_fused_training(false);
  EXPECT_EQ(norm->forward(x).grad_fn()->name().find("RmsNormFn"), std::string::npos);
  set_fused_training(true);
  EXPECT_NE(norm->forward(x).grad_fn()->name().find("RmsNormFn"), std::string::npos);
  torch::NoGradGuard no_grad;
  EXPECT_FALSE(norm->forward(x).requires_grad());
}

TEST(TrainingOps, BadShapesThrow) {
  EXPECT_ANY_THROW(swiglu_fused(torch::randn({2, 3})));
  EXPECT_ANY_THROW(rms_norm_fused(torch::randn({2, 3}), torch::ones({4}), 1e-5));
  EXPECT_ANY_THROW(attention_fused(torch::randn({1, 3, 2, 4}), torch::randn({1, 2, 2, 4}),
                                   torch::randn({1, 2, 2, 4}), {},
                                   0.5));  // 2 kv heads do not divide 3
  EXPECT_ANY_THROW(split_heads_fused(torch::randn({1, 2, 10}), 2, 1, 4, {}, {}));
}

}  // namespace
}  // namespace vla::nn
