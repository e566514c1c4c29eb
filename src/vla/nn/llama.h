// A Llama-style decoder (RMSNorm, SwiGLU MLP, RoPE, grouped-query attention) whose parameter
// names follow Hugging Face's LlamaForCausalLM, so outside checkpoints map by name:
//   model.embed_tokens.weight
//   model.layers.N.input_layernorm.weight
//   model.layers.N.self_attn.{q,k,v,o}_proj.weight
//   model.layers.N.post_attention_layernorm.weight
//   model.layers.N.mlp.{gate,up,down}_proj.weight
//   model.norm.weight
//   lm_head.weight                      (absent when tie_word_embeddings)
#pragma once

#include <torch/torch.h>

#include <cstdint>

#include "vla/nn/attention.h"
#include "vla/nn/linear.h"

namespace vla::nn {

struct LlamaConfig {
  std::int64_t vocab_size = 512;
  std::int64_t hidden_size = 256;
  std::int64_t intermediate_size = 683;
  std::int64_t num_layers = 4;
  std::int64_t num_heads = 4;
  std::int64_t num_kv_heads = 2;
  std::int64_t head_dim = 0;  // 0 = hidden_size / num_heads
  double rms_norm_eps = 1e-5;
  double rope_theta = 10000.0;
  bool tie_word_embeddings = true;

  // Keys follow the Hugging Face config.json names so outside configs map over directly.
  template <class V>
  void visit(V& v) {
    v("vocab_size", vocab_size);
    v("hidden_size", hidden_size);
    v("intermediate_size", intermediate_size);
    v("num_hidden_layers", num_layers);
    v("num_attention_heads", num_heads);
    v("num_key_value_heads", num_kv_heads);
    v("head_dim", head_dim);
    v("rms_norm_eps", rms_norm_eps);
    v("rope_theta", rope_theta);
    v("tie_word_embeddings", tie_word_embeddings);
  }
  void validate() const;  // throws kBadConfig naming the field
  AttentionOptions attention() const;
};

class RMSNormImpl : public torch::nn::Module {
 public:
  RMSNormImpl(std::int64_t dim, double eps);
  torch::Tensor forward(const torch::Tensor& x);
  double eps() const { return eps_; }
  torch::Tensor weight;

 private:
  double eps_;
};
TORCH_MODULE(RMSNorm);

// SwiGLU: down(silu(gate(x)) * up(x)). gate_proj and up_proj weights are two adjacent slices
// of one [2I, C] buffer, so the inference kernel (decoder_kernel.h) runs them as one product.
class SwiGluMlpImpl : public torch::nn::Module {
 public:
  SwiGluMlpImpl(std::int64_t hidden, std::int64_t intermediate);
  torch::Tensor forward(const torch::Tensor& x);
  Linear gate_proj{nullptr}, up_proj{nullptr}, down_proj{nullptr};
};
TORCH_MODULE(SwiGluMlp);

// One pre-norm decoder block: x + attn(norm(x)), then + mlp(norm(x)).
class DecoderLayerImpl : public torch::nn::Module {
 public:
  DecoderLayerImpl(const AttentionOptions& attention, std::int64_t intermediate, double eps);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& positions, const LayerKV* past,
                        const torch::Tensor& mask, LayerKV* present);
  // The `present` keys/values of forward() only (its output unread): norm + k/v projection.
  LayerKV forward_kv(const torch::Tensor& x, const torch::Tensor& positions, const LayerKV* past);
  Attention self_attn{nullptr};
  SwiGluMlp mlp{nullptr};
  RMSNorm input_layernorm{nullptr}, post_attention_layernorm{nullptr};
};
TORCH_MODULE(DecoderLayer);

// The decoder stack without the LM head ("model." in HF names).
class LlamaModelImpl : public torch::nn::Module {
 public:
  explicit LlamaModelImpl(const LlamaConfig& config);
  torch::nn::Embedding embed_tokens{nullptr};
  torch::nn::ModuleList layers{nullptr};
  RMSNorm norm{nullptr};
  std::vector<DecoderLayer> layer_list;
};
TORCH_MODULE(LlamaModel);

class LlamaForCausalLMImpl : public torch::nn::Module {
 public:
  explicit LlamaForCausalLMImpl(const LlamaConfig& config);

  // Runs the decoder over input embeddings [B, T, C] at `positions` [B, T] with `mask`
  // [B or 1, T, S + T] (S = past length). `past` (may be null) holds earlier tokens' keys/values;
  // when `present` is given it receives past + new keys/values per layer (it may be the same
  // object as `past`: the cache then grows in place). Returns final-norm hidden states [B, T, C].
  // With grad mode off and plain float weights it runs decoder_kernel.h (one BLAS call per
  // projection, no per-op dispatch); otherwise eager ops (training, adapters).
  // need_hidden = false (with `present`, and fused_training() on, outside the kernel path): the
  // caller reads only the cache, so the last layer computes just its keys/values and the result
  // is an undefined tensor (a flow loss reads the prefix only through the cache).
  torch::Tensor forward_embeds(const torch::Tensor& embeds, const torch::Tensor& positions,
                               const torch::Tensor& mask, const KVCache* past, KVCache* present,
                               bool need_hidden = true);

  torch::Tensor embed(const torch::Tensor& ids);      // [B, T] int64 -> [B, T, C]
  torch::Tensor logits(const torch::Tensor& hidden);  // [..., C] -> [..., vocab]

  // Convenience for tests: causal forward over ids [B, T] -> logits [B, T, V].
  torch::Tensor forward(const torch::Tensor& ids);

  const LlamaConfig& config() const { return config_; }
  LlamaModel model{nullptr};
  Linear lm_head{nullptr};  // null when tied to embed_tokens

 private:
  // The kernel path of forward_embeds, or an undefined tensor when it does not apply.
  torch::Tensor forward_embeds_kernel(const torch::Tensor& embeds, const torch::Tensor& positions,
                                      const torch::Tensor& mask, const KVCache* past,
                                      KVCache* present);
  LlamaConfig config_;
};
TORCH_MODULE(LlamaForCausalLM);

}  // namespace vla::nn
