// LoRA / MoE-LoRA: base weights untouched by adapter training, merge == unmerged, exact counts.
#include "vla/nn/lora.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <map>

#include "vla/core/error.h"
#include "vla/nn/llama.h"

namespace vla::nn {
namespace {

LlamaConfig tiny_llama() {
  LlamaConfig c;
  c.vocab_size = 40;
  c.hidden_size = 32;
  c.intermediate_size = 48;
  c.num_layers = 2;
  c.num_heads = 4;
  c.num_kv_heads = 2;
  return c;
}

void train_a_little(LlamaForCausalLM& lm, int steps) {
  std::vector<torch::Tensor> trainable;
  for (auto& p : lm->parameters()) {
    if (p.requires_grad()) trainable.push_back(p);
  }
  torch::optim::AdamW opt(trainable, torch::optim::AdamWOptions(1e-2).weight_decay(0.01));
  torch::Tensor ids = torch::randint(0, 40, {4, 12}, torch::kLong);
  for (int i = 0; i < steps; ++i) {
    torch::Tensor logits = lm->forward(ids.narrow(1, 0, 11));
    torch::Tensor loss = torch::nn::functional::cross_entropy(logits.reshape({-1, 40}),
                                                              ids.narrow(1, 1, 11).reshape({-1}));
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
}

TEST(Lora, BaseWeightsBitIdenticalAfterAdapterTraining) {
  torch::manual_seed(4);
  LlamaForCausalLM lm(tiny_llama());
  std::map<std::string, torch::Tensor> before;
  for (const auto& p : lm->named_parameters()) before[p.key()] = p.value().clone();
  LoraConfig cfg;
  cfg.rank = 4;
  cfg.alpha = 8;
  cfg.dropout = 0.1;
  cfg.target_modules = {"attention_modules", "mlp_modules"};
  apply_lora(*lm, cfg, 7);
  torch::Tensor b0 = lm->model->layer_list[0]->self_attn->q_proj->lora_B().clone();
  train_a_little(lm, 5);
  for (const auto& p : lm->named_parameters()) {
    auto it = before.find(p.key());
    if (it == before.end()) continue;  // adapter parameter
    EXPECT_TRUE(torch::equal(it->second, p.value())) << p.key() << " changed";
  }
  // The adapter did train (so the comparison above is meaningful).
  EXPECT_FALSE(torch::equal(b0, lm->model->layer_list[0]->self_attn->q_proj->lora_B()));
}

TEST(Lora, MergedEqualsUnmergedAndUnmergeRestores) {
  torch::manual_seed(5);
  LlamaForCausalLM lm(tiny_llama());
  LoraConfig cfg;
  cfg.rank = 4;
  cfg.alpha = 16;
  cfg.target_modules = {"q_proj", "v_proj", "down_proj"};
  apply_lora(*lm, cfg);
  train_a_little(lm, 3);
  lm->eval();
  torch::NoGradGuard no_grad;
  torch::Tensor w_before = lm->model->layer_list[1]->self_attn->q_proj->weight.clone();
  torch::Tensor ids = torch::randint(0, 40, {2, 10}, torch::kLong);
  torch::Tensor unmerged = lm->forward(ids);
  merge_lora(*lm);
  torch::Tensor merged = lm->forward(ids);
  EXPECT_LE((merged - unmerged).abs().max().item<double>(), 1e-5);
  EXPECT_GT(
      (lm->model->layer_list[1]->self_attn->q_proj->weight - w_before).abs().max().item<double>(),
      0.0);
  unmerge_lora(*lm);
  EXPECT_LE(
      (lm->model->layer_list[1]->self_attn->q_proj->weight - w_before).abs().max().item<double>(),
      1e-6);
  EXPECT_LE((lm->forward(ids) - unmerged).abs().max().item<double>(), 1e-5);
}

TEST(Lora, TrainableCountsMatchTheFormula) {
  const LlamaConfig c = tiny_llama();
  const std::int64_t dh = c.hidden_size / c.num_heads;
  for (std::int64_t experts : {1, 3}) {
    LlamaForCausalLM lm(c);
    const std::int64_t total_before = parameter_report(*lm).total;
    LoraConfig cfg;
    cfg.rank = 8;
    cfg.num_experts = experts;
    cfg.target_modules = {"q_proj", "v_proj"};
    auto adapted = apply_lora(*lm, cfg);
    EXPECT_EQ(adapted.size(), 2u * c.num_layers);
    const std::int64_t expected =
        c.num_layers * (lora_parameter_count(c.hidden_size, c.num_heads * dh, cfg) +
                        lora_parameter_count(c.hidden_size, c.num_kv_heads * dh, cfg));
    // Independent hand count for q (32->32) and v (32->16): r(in+out) per expert (+ scale head).
    const std::int64_t hand =
        experts == 1 ? 2 * (8 * 64 + 8 * 48) : 2 * (3 * 8 * 64 + 3 * 33 + 3 * 8 * 48 + 3 * 33);
    EXPECT_EQ(expected, hand);
    ParameterReport r = parameter_report(*lm);
    EXPECT_EQ(r.trainable, expected);
    EXPECT_EQ(r.total, total_before + expected);
  }
}

TEST(Lora, BiasModes) {
  for (auto [mode, expect_bias_trainable] : std::vector<std::pair<LoraBias, bool>>{
           {LoraBias::kNone, false}, {LoraBias::kLoraOnly, true}}) {
    Linear a(8, 8), b(8, 8);
    auto root = std::make_shared<torch::nn::Module>();
    root->register_module("q_proj", a);
    root->register_module("other", b);
    LoraConfig cfg;
    cfg.rank = 2;
    cfg.bias = to_string(mode);
    cfg.target_modules = {"q_proj"};
    apply_lora(*root, cfg);
    EXPECT_EQ(a->bias.requires_grad(), expect_bias_trainable);
    EXPECT_FALSE(b->bias.requires_grad());
    EXPECT_FALSE(a->weight.requires_grad());
    EXPECT_TRUE(a->lora_A().requires_grad());
  }
}

TEST(Lora, TargetPatterns) {
  EXPECT_TRUE(matches_target("model.layers.3.self_attn.q_proj", {"q_proj"}));
  EXPECT_FALSE(matches_target("model.layers.3.self_attn.xq_proj", {"q_proj"}));
  EXPECT_TRUE(matches_target("model.layers.3.mlp.up_proj", {"model.layers.*.mlp.*"}));
  EXPECT_TRUE(
      matches_target("backbone.model.layers.0.mlp.gate_proj", {"language_layers", "mlp_modules"}));
  EXPECT_FALSE(matches_target("backbone.model.layers.0.self_attn.q_proj",
                              {"language_layers", "mlp_modules"}));
  EXPECT_FALSE(
      matches_target("vision.encoder.layers.0.mlp.fc1", {"language_layers", "mlp_modules"}));
  EXPECT_TRUE(matches_target("vision.encoder.layers.0.mlp.fc1", {"vision_layers"}));
  LlamaForCausalLM lm(tiny_llama());
  LoraConfig cfg;
  cfg.target_modules = {"no_such_proj"};
  EXPECT_THROW(apply_lora(*lm, cfg), vla::Error);
}

TEST(MoeLora, GatesArePerTokenAndUpdateFollowsTheFormula) {
  torch::manual_seed(6);
  Linear l(6, 5);
  l->add_adapter({2, 4.0, 0.0, 3});
  {
    torch::NoGradGuard g;
    l->lora_B().normal_();
  }
  torch::NoGradGuard g;
  torch::Tensor x = torch::randn({4, 7, 6});
  torch::Tensor lam = l->gates(x);  // [4, 7, 3]
  EXPECT_LE((lam.sum(-1) - 1).abs().max().item<double>(), 1e-6);
  EXPECT_GT((lam[0][0] - lam[1][3]).abs().max().item<double>(), 1e-6);  // differs per token
  torch::Tensor expected = torch::nn::functional::linear(x, l->weight, l->bias);
  for (int i = 0; i < 3; ++i) {
    torch::Tensor bi_ai = torch::matmul(l->lora_B()[i], l->lora_A()[i]);  // [out, in]
    expected =
        expected + lam.select(-1, i).unsqueeze(-1) * torch::matmul(x, bi_ai.t()) * (4.0 / 2.0);
  }
  EXPECT_LE((l->forward(x) - expected).abs().max().item<double>(), 1e-5);
  EXPECT_THROW(l->merge(), vla::Error);
}

// InstructVLA stage 2: the language adapter starts silent (the layer computes what the action
// adapter did), its gates follow 2 sigma(gate(x)) per token, and only it and the gate train.
TEST(LanguageLora, StartsAtTheExpertThenTrainsOnlyTheLanguageSide) {
  torch::manual_seed(8);
  LlamaForCausalLM lm(tiny_llama());
  LoraConfig action;
  action.rank = 4;
  action.alpha = 8;
  action.target_modules = {"attention_modules"};
  apply_lora(*lm, action, 1);
  {
    torch::NoGradGuard g;  // a trained action adapter, not a zero one
    for (auto& p : lm->named_parameters()) {
      if (p.key().find("lora_B") != std::string::npos) p.value().normal_(0.0, 0.1);
    }
  }
  torch::Tensor ids = torch::randint(0, 40, {2, 9}, torch::kLong);
  torch::Tensor expert_logits;
  {
    torch::NoGradGuard g;
    expert_logits = lm->forward(ids);
  }
  std::map<std::string, torch::Tensor> before;
  for (const auto& p : lm->named_parameters()) before[p.key()] = p.value().clone();

  LoraConfig language = action;
  language.target_modules = {"q_proj", "v_proj"};
  const std::vector<std::string> adapted = add_language_lora(*lm, language, 2);
  EXPECT_EQ(adapted.size(), 4u);  // q and v of 2 layers
  {
    torch::NoGradGuard g;
    EXPECT_LE((lm->forward(ids) - expert_logits).abs().max().item<double>(), 1e-6);
  }
  for (const auto& p : lm->named_parameters()) {
    const bool language_side = p.key().find("lora_lang_") != std::string::npos ||
                               p.key().find("lora_gate.") != std::string::npos;
    EXPECT_EQ(p.value().requires_grad(), language_side) << p.key();
  }
  train_a_little(lm, 5);
  for (const auto& p : lm->named_parameters()) {
    auto it = before.find(p.key());
    if (it == before.end()) continue;
    EXPECT_TRUE(torch::equal(it->second, p.value())) << p.key() << " changed";
  }
  Linear& q = lm->model->layer_list[0]->self_attn->q_proj;
  ASSERT_TRUE(q->is_gated());
  torch::NoGradGuard g;
  const torch::Tensor x = torch::randn({3, 5, 32});
  const torch::Tensor lam = q->gates(x);  // [3, 5, 2], moved off 1 by training
  EXPECT_GT((lam - 1).abs().max().item<double>(), 1e-4);
  EXPECT_GT((lam[0][0] - lam[2][4]).abs().max().item<double>(), 1e-6);  // per token
  const auto params = q->named_parameters(true);
  const torch::Tensor a_lang = params["lora_lang_A"], b_lang = params["lora_lang_B"];
  EXPECT_GT(b_lang.abs().max().item<double>(), 0.0);
  const torch::Tensor expected =
      torch::nn::functional::linear(x, q->weight, q->bias) +
      lam.narrow(-1, 0, 1) * torch::matmul(x, torch::matmul(q->lora_B(), q->lora_A()).t()) * 2.0 +
      lam.narrow(-1, 1, 1) * torch::matmul(x, torch::matmul(b_lang, a_lang).t()) * 2.0;
  EXPECT_LE((q->forward(x) - expected).abs().max().item<double>(), 1e-5);
  EXPECT_THROW(q->merge(), vla::Error);
  EXPECT_THROW(q->add_language_adapter({4, 8.0, 0.0, 1}), vla::Error);  // already gated
}

TEST(LanguageLora, NeedsAPlainActionAdapter) {
  LlamaForCausalLM lm(tiny_llama());
  LoraConfig language;
  language.rank = 4;
  language.target_modules = {"q_proj"};
  EXPECT_THROW(add_language_lora(*lm, language), vla::Error);  // no action adapter yet
  LoraConfig moe = language;
  moe.num_experts = 2;
  apply_lora(*lm, moe);
  EXPECT_THROW(add_language_lora(*lm, language), vla::Error);  // MoE layers do not qualify
  Linear plain(4, 3);
  EXPECT_THROW(plain->add_language_adapter({2, 4.0, 0.0, 1}), vla::Error);
  language.num_experts = 3;
  EXPECT_THROW(add_language_lora(*lm, language), vla::Error);
}

}  // namespace
}  // namespace vla::nn
