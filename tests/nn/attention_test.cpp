// Attention: KV-cache incremental decoding equals full recomputation; masks block what they say.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "vla/nn/attention_mask.h"
#include "vla/nn/llama.h"

namespace vla::nn {
namespace {

LlamaConfig tiny_llama() {
  LlamaConfig c;
  c.vocab_size = 50;
  c.hidden_size = 32;
  c.intermediate_size = 64;
  c.num_layers = 2;
  c.num_heads = 4;
  c.num_kv_heads = 2;  // grouped-query
  return c;
}

torch::Tensor positions(std::int64_t b, std::int64_t start, std::int64_t t) {
  return torch::arange(start, start + t, torch::kLong).unsqueeze(0).expand({b, t});
}

TEST(Attention, KvCacheIncrementalDecodingEqualsFullRecomputation) {
  torch::manual_seed(1);
  LlamaForCausalLM lm(tiny_llama());
  lm->eval();
  torch::NoGradGuard no_grad;
  const std::int64_t b = 2, t = 9, prompt = 4;
  torch::Tensor ids = torch::randint(0, 50, {b, t}, torch::kLong);
  torch::Tensor full = lm->forward(ids);  // [B, T, V]

  KVCache cache;
  torch::Tensor h = lm->forward_embeds(lm->embed(ids.narrow(1, 0, prompt)), positions(b, 0, prompt),
                                       causal_mask(prompt), nullptr, &cache);
  std::vector<torch::Tensor> steps = {lm->logits(h)};
  for (std::int64_t i = prompt; i < t; ++i) {
    torch::Tensor mask = suffix_mask(torch::ones({b, i}, torch::kBool), 1, true);
    h = lm->forward_embeds(lm->embed(ids.narrow(1, i, 1)), positions(b, i, 1), mask, &cache,
                           &cache);
    steps.push_back(lm->logits(h));
  }
  EXPECT_EQ(cache.length(), t);
  torch::Tensor incremental = torch::cat(steps, 1);
  EXPECT_LE((incremental - full).abs().max().item<double>(), 1e-5);
}

TEST(Attention, MaskedTokensHaveNoInfluence) {
  torch::manual_seed(2);
  LlamaForCausalLM lm(tiny_llama());
  torch::NoGradGuard no_grad;
  const std::int64_t b = 1, t = 8;
  // π0 layout: tokens 0..3 prefix (block 0), 4..5 one bidirectional block, 6, 7 causal; token 2
  // is padding.
  torch::Tensor blocks = torch::tensor({0, 0, 0, 0, 1, 1, 2, 3}, torch::kLong).unsqueeze(0);
  torch::Tensor valid = torch::tensor({1, 1, 0, 1, 1, 1, 1, 1}, torch::kBool).unsqueeze(0);
  torch::Tensor mask = block_attention_mask(blocks, valid);
  EXPECT_TRUE(mask[0][0][3].item<bool>());   // prefix is bidirectional
  EXPECT_FALSE(mask[0][0][4].item<bool>());  // prefix never sees the suffix
  EXPECT_TRUE(mask[0][4][5].item<bool>());   // inside one block: bidirectional
  EXPECT_FALSE(mask[0][6][7].item<bool>());  // causal suffix
  EXPECT_FALSE(mask[0][5][2].item<bool>());  // padding is never a key

  torch::Tensor x = torch::randn({b, t, 32});
  auto pos = positions(b, 0, t);
  torch::Tensor base = lm->forward_embeds(x, pos, mask, nullptr, nullptr);
  // Perturb the padding token and the last suffix token: the prefix and the tokens before the
  // last one must not change at all.
  torch::Tensor y = x.clone();
  y[0][2] += torch::randn({32}) * 10;
  y[0][7] += torch::randn({32}) * 10;
  torch::Tensor moved = lm->forward_embeds(y, pos, mask, nullptr, nullptr);
  for (std::int64_t i : {0, 1, 3, 4, 5, 6}) {
    EXPECT_EQ((moved[0][i] - base[0][i]).abs().max().item<double>(), 0.0) << "token " << i;
  }
  // ...and perturbing a visible prefix token does change the suffix (the test can fail).
  torch::Tensor z = x.clone();
  z[0][1] += 1.0;
  torch::Tensor changed = lm->forward_embeds(z, pos, mask, nullptr, nullptr);
  EXPECT_GT((changed[0][6] - base[0][6]).abs().max().item<double>(), 1e-4);
}

TEST(Attention, GroupedQueryMatchesRepeatedKeys) {
  torch::manual_seed(3);
  torch::Tensor q = torch::randn({2, 4, 5, 8});
  torch::Tensor k = torch::randn({2, 2, 7, 8});
  torch::Tensor v = torch::randn({2, 2, 7, 8});
  torch::Tensor out = grouped_attention(q, k, v, {});
  torch::Tensor kr = k.repeat_interleave(2, 1), vr = v.repeat_interleave(2, 1);
  torch::Tensor ref =
      torch::matmul(torch::softmax(torch::matmul(q, kr.transpose(2, 3)) / std::sqrt(8.0), -1), vr);
  EXPECT_LE((out - ref).abs().max().item<double>(), 1e-5);
}

TEST(Llama, ParameterNamesFollowHuggingFace) {
  LlamaConfig c = tiny_llama();
  c.tie_word_embeddings = false;
  LlamaForCausalLM lm(c);
  auto params = lm->named_parameters();
  for (const char* name :
       {"model.embed_tokens.weight", "model.layers.0.self_attn.q_proj.weight",
        "model.layers.1.self_attn.k_proj.weight", "model.layers.1.mlp.gate_proj.weight",
        "model.layers.0.mlp.down_proj.weight", "model.layers.0.input_layernorm.weight",
        "model.layers.0.post_attention_layernorm.weight", "model.norm.weight", "lm_head.weight"}) {
    EXPECT_NE(params.find(name), nullptr) << name;
  }
  EXPECT_EQ(params["model.layers.0.self_attn.k_proj.weight"].sizes(), (torch::IntArrayRef{16, 32}));
}

}  // namespace
}  // namespace vla::nn
