// The action expert's inference kernel (ActionExpertImpl::Prepared, decoder_kernel.h) against its
// eager forward: same velocities for a batch over an expanded, partly masked prefix, across
// repeated steps on one Prepared; and the cases that keep the eager path.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "test_util.h"
#include "vla/policy/heads/action_expert.h"

namespace vla::policy {
namespace {

constexpr std::int64_t kChunkH = 4, kChunkD = 3;

ExpertConfig expert_config() {
  ExpertConfig e;
  e.hidden_size = 24;
  e.intermediate_size = 40;
  e.num_layers = 3;  // more expert layers than backbone layers: the layer mapping is exercised
  return e;
}

TEST(ExpertKernel, MatchesEagerForwardOverRepeatedSteps) {
  torch::manual_seed(4);
  nn::LlamaForCausalLM lm(testing::tiny_backbone());
  HeadContext one = testing::fixed_context(lm, /*p=*/6);
  one.prefix_kv.key_valid[0][2] = false;  // a padded prefix key the actions must not see
  ActionExpert expert(expert_config(), lm->config(), kChunkH, kChunkD);
  HeadContext ctx = one.expand(3);
  torch::Tensor a = torch::randn({3, kChunkH, kChunkD});
  ActionExpertImpl::Prepared p;
  {
    torch::NoGradGuard g;
    p = expert->prepare(ctx, kChunkH);
  }
  ASSERT_TRUE(p.kernel);
  for (double t0 : {0.0, 0.45}) {
    torch::Tensor tau = torch::tensor({t0, t0 + 0.1, 0.9}, torch::kFloat);
    torch::Tensor eager = expert->forward(ctx, a, tau).detach();  // grad mode: eager ops
    torch::Tensor kernel;
    {
      torch::NoGradGuard g;
      kernel = expert->forward(ctx, a, tau, p).clone();
    }
    EXPECT_LT((eager - kernel).abs().max().item<double>(), 1e-5) << "t0 = " << t0;
    EXPECT_GT(eager.abs().max().item<double>(), 1e-3);  // not a trivially zero output
  }
}

TEST(ExpertKernel, PrepareKeepsEagerPathWhenGradIsOn) {
  nn::LlamaForCausalLM lm(testing::tiny_backbone());
  HeadContext ctx = testing::fixed_context(lm);
  ActionExpert expert(expert_config(), lm->config(), kChunkH, kChunkD);
  EXPECT_FALSE(expert->prepare(ctx, kChunkH).kernel);  // training needs autograd
  torch::NoGradGuard g;
  EXPECT_TRUE(expert->prepare(ctx, kChunkH).kernel);
}

}  // namespace
}  // namespace vla::policy
