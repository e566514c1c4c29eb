#include "vla/nn/llama.h"

#include "vla/core/error.h"
#include "vla/nn/attention_mask.h"

namespace vla::nn {

void LlamaConfig::validate() const {
  auto positive = [](std::int64_t v, const char* name) {
    if (v <= 0)
      throw_bad_config(std::string("backbone.") + name + " must be positive, got " +
                       std::to_string(v));
  };
  positive(vocab_size, "vocab_size");
  positive(hidden_size, "hidden_size");
  positive(intermediate_size, "intermediate_size");
  positive(num_layers, "num_layers");
  positive(num_heads, "num_heads");
  positive(num_kv_heads, "num_kv_heads");
  if (num_heads % num_kv_heads != 0)
    throw_bad_config("backbone.num_kv_heads must divide num_heads");
  if (head_dim == 0 && hidden_size % num_heads != 0) {
    throw_bad_config("backbone.hidden_size must be divisible by num_heads (or set head_dim)");
  }
  if (attention().resolved_head_dim() % 2 != 0)
    throw_bad_config("backbone head_dim must be even (RoPE)");
}

AttentionOptions LlamaConfig::attention() const {
  AttentionOptions a;
  a.hidden_size = hidden_size;
  a.num_heads = num_heads;
  a.num_kv_heads = num_kv_heads;
  a.head_dim = head_dim;
  a.use_rope = true;
  a.rope_theta = rope_theta;
  a.bias = false;
  return a;
}

RMSNormImpl::RMSNormImpl(std::int64_t dim, double eps) : eps_(eps) {
  weight = register_parameter("weight", torch::ones({dim}));
}

torch::Tensor RMSNormImpl::forward(const torch::Tensor& x) {
  return x * torch::rsqrt(x.pow(2).mean(-1, /*keepdim=*/true) + eps_) * weight;
}

SwiGluMlpImpl::SwiGluMlpImpl(std::int64_t hidden, std::int64_t intermediate) {
  gate_proj = register_module("gate_proj", Linear(hidden, intermediate, false));
  up_proj = register_module("up_proj", Linear(hidden, intermediate, false));
  down_proj = register_module("down_proj", Linear(intermediate, hidden, false));
}

torch::Tensor SwiGluMlpImpl::forward(const torch::Tensor& x) {
  return down_proj->forward(torch::silu(gate_proj->forward(x)) * up_proj->forward(x));
}

DecoderLayerImpl::DecoderLayerImpl(const AttentionOptions& attention, std::int64_t intermediate,
                                   double eps) {
  self_attn = register_module("self_attn", Attention(attention));
  mlp = register_module("mlp", SwiGluMlp(attention.hidden_size, intermediate));
  input_layernorm = register_module("input_layernorm", RMSNorm(attention.hidden_size, eps));
  post_attention_layernorm =
      register_module("post_attention_layernorm", RMSNorm(attention.hidden_size, eps));
}

torch::Tensor DecoderLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& positions,
                                        const LayerKV* past, const torch::Tensor& mask,
                                        LayerKV* present) {
  torch::Tensor h =
      x + self_attn->forward(input_layernorm->forward(x), positions, past, mask, present);
  return h + mlp->forward(post_attention_layernorm->forward(h));
}

LlamaModelImpl::LlamaModelImpl(const LlamaConfig& c) {
  embed_tokens = register_module("embed_tokens", torch::nn::Embedding(c.vocab_size, c.hidden_size));
  {
    torch::NoGradGuard no_grad;
    embed_tokens->weight.normal_(0.0, 0.02);  // HF initializer_range
  }
  layers = register_module("layers", torch::nn::ModuleList());
  for (std::int64_t i = 0; i < c.num_layers; ++i) {
    layer_list.push_back(DecoderLayer(c.attention(), c.intermediate_size, c.rms_norm_eps));
    layers->push_back(layer_list.back());
  }
  norm = register_module("norm", RMSNorm(c.hidden_size, c.rms_norm_eps));
}

LlamaForCausalLMImpl::LlamaForCausalLMImpl(const LlamaConfig& config) : config_(config) {
  config_.validate();
  model = register_module("model", LlamaModel(config_));
  if (!config_.tie_word_embeddings) {
    lm_head = register_module("lm_head", Linear(config_.hidden_size, config_.vocab_size, false));
  }
}

torch::Tensor LlamaForCausalLMImpl::embed(const torch::Tensor& ids) {
  return model->embed_tokens->forward(ids);
}

torch::Tensor LlamaForCausalLMImpl::logits(const torch::Tensor& hidden) {
  if (lm_head) return lm_head->forward(hidden);
  return torch::matmul(hidden, model->embed_tokens->weight.t());
}

torch::Tensor LlamaForCausalLMImpl::forward_embeds(const torch::Tensor& embeds,
                                                   const torch::Tensor& positions,
                                                   const torch::Tensor& mask, const KVCache* past,
                                                   KVCache* present) {
  const std::size_t n = model->layer_list.size();
  if (past != nullptr && !past->layers.empty() && past->layers.size() != n) {
    throw_invalid_argument("KV cache has " + std::to_string(past->layers.size()) +
                           " layers, model has " + std::to_string(n));
  }
  std::vector<LayerKV> fresh(present ? n : 0);
  torch::Tensor h = embeds;
  for (std::size_t i = 0; i < n; ++i) {
    const LayerKV* p = (past != nullptr && !past->layers.empty()) ? &past->layers[i] : nullptr;
    h = model->layer_list[i]->forward(h, positions, p, mask, present ? &fresh[i] : nullptr);
  }
  if (present != nullptr) present->layers = std::move(fresh);
  return model->norm->forward(h);
}

torch::Tensor LlamaForCausalLMImpl::forward(const torch::Tensor& ids) {
  const std::int64_t b = ids.size(0), t = ids.size(1);
  torch::Tensor pos = torch::arange(t, torch::kLong).unsqueeze(0).expand({b, t});
  return logits(forward_embeds(embed(ids), pos, causal_mask(t), nullptr, nullptr));
}

}  // namespace vla::nn
