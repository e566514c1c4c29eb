#include "vla/nn/llama.h"

#include "vla/core/error.h"
#include "vla/core/rng_torch.h"
#include "vla/nn/attention_mask.h"
#include "vla/nn/decoder_kernel.h"
#include "vla/nn/training_ops.h"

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
  if (fused_training() && torch::GradMode::is_enabled() && x.scalar_type() == torch::kFloat &&
      x.device().is_cpu() && weight.scalar_type() == torch::kFloat) {
    return rms_norm_fused(x, weight, eps_);
  }
  return x * torch::rsqrt(x.pow(2).mean(-1, /*keepdim=*/true) + eps_) * weight;
}

SwiGluMlpImpl::SwiGluMlpImpl(std::int64_t hidden, std::int64_t intermediate) {
  gate_proj = register_module("gate_proj", Linear(hidden, intermediate, false));
  up_proj = register_module("up_proj", Linear(hidden, intermediate, false));
  down_proj = register_module("down_proj", Linear(intermediate, hidden, false));
  fuse_weights({gate_proj.get(), up_proj.get()});
}

torch::Tensor SwiGluMlpImpl::forward(const torch::Tensor& x) {
  if (x.scalar_type() == torch::kFloat && fused_training_applies(*gate_proj) &&
      fused_training_applies(*up_proj)) {
    // gate/up as one product; SwiGLU as one op whose backward writes one [.., 2I] gradient.
    torch::Tensor gu =
        torch::nn::functional::linear(x, fused_weight({gate_proj->weight, up_proj->weight}));
    return down_proj->forward(swiglu_fused(gu));
  }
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

LayerKV DecoderLayerImpl::forward_kv(const torch::Tensor& x, const torch::Tensor& positions,
                                     const LayerKV* past) {
  return self_attn->project_kv(input_layernorm->forward(x), positions, past);
}

LlamaModelImpl::LlamaModelImpl(const LlamaConfig& c) {
  embed_tokens = register_module("embed_tokens", torch::nn::Embedding(c.vocab_size, c.hidden_size));
  {
    torch::NoGradGuard no_grad;
    // HF initializer_range; the caller's TorchGeneratorScope if any (Policy::create).
    embed_tokens->weight.normal_(0.0, 0.02, scoped_torch_generator());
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
                                                   KVCache* present, bool need_hidden) {
  const std::size_t n = model->layer_list.size();
  if (past != nullptr && !past->layers.empty() && past->layers.size() != n) {
    throw_invalid_argument("KV cache has " + std::to_string(past->layers.size()) +
                           " layers, model has " + std::to_string(n));
  }
  if (torch::Tensor out = forward_embeds_kernel(embeds, positions, mask, past, present);
      out.defined()) {
    return out;
  }
  std::vector<LayerKV> fresh(present ? n : 0);
  // Only the cache is read: the last layer's attention output, MLP and the final norm feed
  // nothing, so it computes its keys/values alone (the loss and gradients are unchanged).
  const bool kv_only = !need_hidden && present != nullptr && n > 0 && fused_training();
  torch::Tensor h = embeds;
  for (std::size_t i = 0; i < n; ++i) {
    const LayerKV* p = (past != nullptr && !past->layers.empty()) ? &past->layers[i] : nullptr;
    if (kv_only && i + 1 == n) {
      fresh[i] = model->layer_list[i]->forward_kv(h, positions, p);
      break;
    }
    h = model->layer_list[i]->forward(h, positions, p, mask, present ? &fresh[i] : nullptr);
  }
  if (present != nullptr) present->layers = std::move(fresh);
  if (kv_only) return {};
  return model->norm->forward(h);
}

torch::Tensor LlamaForCausalLMImpl::forward_embeds_kernel(const torch::Tensor& embeds,
                                                          const torch::Tensor& positions,
                                                          const torch::Tensor& mask,
                                                          const KVCache* past, KVCache* present) {
  const bool has_past = past != nullptr && !past->layers.empty();
  if (torch::GradMode::is_enabled() || embeds.scalar_type() != torch::kFloat ||
      !embeds.device().is_cpu() || embeds.dim() != 3 || !positions.defined() ||
      positions.dim() != 2 || (mask.defined() && mask.dim() != 3) ||
      model->norm->weight.scalar_type() != torch::kFloat) {
    return {};
  }
  for (auto& layer : model->layer_list)
    if (!kernel_supports(*layer)) return {};
  if (has_past) {
    for (const auto& kv : past->layers)
      if (!kv_rows_supported(kv)) return {};
  }
  const AttentionOptions a = config_.attention();
  const std::int64_t b = embeds.size(0), t = embeds.size(1), c = embeds.size(2);
  const std::int64_t hkv = a.num_kv_heads, dh = a.resolved_head_dim(), half = dh / 2;
  const std::int64_t s = has_past ? past->length() : 0;
  if (mask.defined() && (mask.size(1) != t || mask.size(2) != s + t)) {
    throw_invalid_argument("Attention: mask covers " + std::to_string(mask.size(-1)) +
                           " keys but there are " + std::to_string(s + t));
  }
  torch::Tensor h = embeds.contiguous().clone();  // the kernel works in place
  const torch::Tensor pos = positions.to(torch::kLong).contiguous();
  const torch::Tensor m = mask.defined() ? mask.to(torch::kBool).contiguous() : torch::Tensor();
  // RoPE tables once per call, shared by every layer.
  std::vector<float> cos(static_cast<std::size_t>(b * t * half)), sin(cos.size());
  for (std::int64_t r = 0; r < b; ++r) {
    const std::int64_t pr = pos.size(0) == 1 ? 0 : r;
    rope_table(pos.data_ptr<std::int64_t>() + pr * t, t, dh, a.rope_theta,
               cos.data() + r * t * half, sin.data() + r * t * half);
  }
  KernelWorkspace ws;
  std::vector<LayerKV> fresh(present ? model->layer_list.size() : 0);
  for (std::size_t i = 0; i < model->layer_list.size(); ++i) {
    LayerKV out;
    if (present != nullptr) {
      out.key = torch::empty({b, hkv, s + t, dh}, torch::kFloat);
      out.value = torch::empty({b, hkv, s + t, dh}, torch::kFloat);
      if (has_past) {
        out.key.narrow(2, 0, s).copy_(past->layers[i].key);
        out.value.narrow(2, 0, s).copy_(past->layers[i].value);
      }
    }
    for (std::int64_t r = 0; r < b; ++r) {
      const KVRows rows = has_past ? kv_rows(past->layers[i], r) : KVRows{};
      KVOut kv;
      if (present != nullptr) {
        kv = {out.key.data_ptr<float>() + (r * hkv * (s + t) + s) * dh,
              out.value.data_ptr<float>() + (r * hkv * (s + t) + s) * dh, (s + t) * dh, dh};
      }
      const bool* mr = nullptr;
      if (m.defined()) mr = m.data_ptr<bool>() + (m.size(0) == 1 ? 0 : r) * m.stride(0);
      decoder_layer_kernel(*model->layer_list[i], h.data_ptr<float>() + r * t * c, t,
                           cos.data() + r * t * half, sin.data() + r * t * half, rows, mr,
                           m.defined() ? m.stride(1) : 0, present != nullptr ? &kv : nullptr, ws);
    }
    if (present != nullptr) fresh[i] = out;
  }
  if (present != nullptr) present->layers = std::move(fresh);
  rms_norm_rows(h.data_ptr<float>(), b * t, c, model->norm->weight.data_ptr<float>(),
                model->norm->eps(), h.data_ptr<float>());
  return h;
}

torch::Tensor LlamaForCausalLMImpl::forward(const torch::Tensor& ids) {
  const std::int64_t b = ids.size(0), t = ids.size(1);
  torch::Tensor pos = torch::arange(t, torch::kLong).unsqueeze(0).expand({b, t});
  return logits(forward_embeds(embed(ids), pos, causal_mask(t), nullptr, nullptr));
}

}  // namespace vla::nn
