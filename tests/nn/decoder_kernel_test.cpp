// The decoder inference kernel (decoder_kernel.h) against the eager decoder it replaces: same
// hidden states and KV cache for a masked, batched prefill and for an incremental decode step,
// the fused q/k/v and gate/up storage, and the cases that must stay on the eager path.
#include "vla/nn/decoder_kernel.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "vla/nn/attention_mask.h"
#include "vla/nn/llama.h"

namespace vla::nn {
namespace {

LlamaConfig tiny() {
  LlamaConfig c;
  c.vocab_size = 50;
  c.hidden_size = 32;
  c.intermediate_size = 56;
  c.num_layers = 2;
  c.num_heads = 4;
  c.num_kv_heads = 2;
  return c;
}

double max_diff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

TEST(DecoderKernel, MatchesEagerForMaskedPrefillAndIncrementalDecode) {
  torch::manual_seed(3);
  LlamaForCausalLM lm(tiny());
  for (auto& p : lm->parameters()) {  // non-trivial norms
    torch::NoGradGuard g;
    if (p.dim() == 1) p.uniform_(0.5, 1.5);
  }
  const std::int64_t b = 2, t = 5;
  torch::Tensor x = torch::randn({b, t, 32});
  torch::Tensor pos = torch::arange(t, torch::kLong).unsqueeze(0).expand({b, t}) + 2;
  torch::Tensor valid = torch::ones({b, t}, torch::kBool);
  valid[1][4] = false;  // a padded key in row 1
  torch::Tensor blocks = torch::tensor({0, 0, 0, 1, 2}, torch::kLong).unsqueeze(0).expand({b, t});
  torch::Tensor mask = block_attention_mask(blocks, valid);

  KVCache eager_kv, kernel_kv;
  torch::Tensor eager = lm->forward_embeds(x, pos, mask, nullptr, &eager_kv).detach();
  ASSERT_TRUE(eager.requires_grad() || torch::GradMode::is_enabled());  // eager path ran
  torch::Tensor kernel;
  {
    torch::NoGradGuard g;
    ASSERT_TRUE(kernel_supports(*lm->model->layer_list[0]));
    kernel = lm->forward_embeds(x, pos, mask, nullptr, &kernel_kv);
  }
  EXPECT_LT(max_diff(eager, kernel), 1e-5);
  ASSERT_EQ(kernel_kv.layers.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_LT(max_diff(eager_kv.layers[i].key.detach(), kernel_kv.layers[i].key), 1e-5);
    EXPECT_LT(max_diff(eager_kv.layers[i].value.detach(), kernel_kv.layers[i].value), 1e-5);
  }

  // One decode step over the cache (read in place by the kernel, concatenated by eager).
  torch::Tensor x1 = torch::randn({b, 1, 32});
  torch::Tensor pos1 = torch::full({b, 1}, t + 2, torch::kLong);
  torch::Tensor m1 = suffix_mask(valid, 1, /*causal=*/true);
  KVCache e2, k2;
  for (auto& l : eager_kv.layers) l = {l.key.detach(), l.value.detach()};
  torch::Tensor eager1 = lm->forward_embeds(x1, pos1, m1, &eager_kv, &e2).detach();
  torch::Tensor kernel1;
  {
    torch::NoGradGuard g;
    kernel1 = lm->forward_embeds(x1, pos1, m1, &kernel_kv, &k2);
  }
  EXPECT_LT(max_diff(eager1, kernel1), 1e-5);
  EXPECT_EQ(k2.layers[0].key.size(2), t + 1);
  EXPECT_LT(max_diff(e2.layers[1].value.detach(), k2.layers[1].value), 1e-5);
}

TEST(DecoderKernel, ProjectionWeightsShareOneBufferAndKeepTheirNames) {
  LlamaForCausalLM lm(tiny());
  auto& layer = *lm->model->layer_list[0];
  const float* q = layer.self_attn->q_proj->weight.data_ptr<float>();
  EXPECT_EQ(layer.self_attn->k_proj->weight.data_ptr<float>(), q + 32 * 32);
  EXPECT_EQ(layer.self_attn->v_proj->weight.data_ptr<float>(), q + 32 * 32 + 16 * 32);
  const float* g = layer.mlp->gate_proj->weight.data_ptr<float>();
  EXPECT_EQ(layer.mlp->up_proj->weight.data_ptr<float>(), g + 56 * 32);
  auto named = lm->named_parameters();
  ASSERT_NE(named.find("model.layers.0.self_attn.k_proj.weight"), nullptr);
  EXPECT_EQ(named["model.layers.0.self_attn.k_proj.weight"].sizes(),
            (std::vector<std::int64_t>{16, 32}));
  // Loading by copy_ (as checkpoints do) writes through to the shared buffer.
  {
    torch::NoGradGuard ng;
    named["model.layers.0.self_attn.k_proj.weight"].fill_(0.25);
  }
  EXPECT_FLOAT_EQ(q[32 * 32], 0.25f);
  EXPECT_NE(q[32 * 32 - 1], 0.25f);  // q untouched
}

TEST(DecoderKernel, StaysEagerWithGradOrUnmergedAdapters) {
  LlamaForCausalLM lm(tiny());
  auto& layer = *lm->model->layer_list[1];
  EXPECT_FALSE(kernel_supports(layer));  // grad mode on: autograd needs eager ops
  torch::NoGradGuard g;
  EXPECT_TRUE(kernel_supports(layer));
  layer.self_attn->v_proj->add_adapter({});
  EXPECT_FALSE(kernel_supports(layer));
  layer.self_attn->v_proj->merge();
  EXPECT_TRUE(kernel_supports(layer));
}

}  // namespace
}  // namespace vla::nn
