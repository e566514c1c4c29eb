// ViT image encoder (SigLIP-like names): patch embedding by a strided convolution, learned or
// fixed sinusoidal positions, pre-norm transformer blocks (LayerNorm, MHA, GELU MLP).
//   embeddings.patch_embedding.{weight,bias}, embeddings.position_embedding (learned only)
//   encoder.layers.N.{layer_norm1,layer_norm2}.{weight,bias}
//   encoder.layers.N.self_attn.{q,k,v,o}_proj.{weight,bias}, encoder.layers.N.mlp.{fc1,fc2}.*
//   post_layernorm.{weight,bias}
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "vla/nn/attention.h"
#include "vla/nn/linear.h"

namespace vla::nn {

struct VitConfig {
  std::int64_t image_size = 64;  // square input, pixels
  std::int64_t patch_size = 8;
  std::int64_t channels = 3;
  std::int64_t hidden_size = 128;
  std::int64_t num_layers = 2;
  std::int64_t num_heads = 4;
  std::int64_t intermediate_size = 256;
  std::string positions = "learned";  // "learned" | "sinusoidal"

  std::int64_t num_patches() const { return (image_size / patch_size) * (image_size / patch_size); }
  template <class V>
  void visit(V& v) {
    v("image_size", image_size);
    v("patch_size", patch_size);
    v("channels", channels);
    v("hidden_size", hidden_size);
    v("num_layers", num_layers);
    v("num_heads", num_heads);
    v("intermediate_size", intermediate_size);
    v("positions", positions);
  }
  void validate() const;
};

// Fixed 2-D sine/cosine positions [grid*grid, dim] (MAE style: half the channels per axis).
torch::Tensor sinusoidal_positions_2d(std::int64_t grid, std::int64_t dim);

class VitMlpImpl : public torch::nn::Module {
 public:
  VitMlpImpl(std::int64_t hidden, std::int64_t intermediate);
  torch::Tensor forward(const torch::Tensor& x);
  Linear fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(VitMlp);

class VitLayerImpl : public torch::nn::Module {
 public:
  explicit VitLayerImpl(const VitConfig& c);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::LayerNorm layer_norm1{nullptr}, layer_norm2{nullptr};
  Attention self_attn{nullptr};
  VitMlp mlp{nullptr};
};
TORCH_MODULE(VitLayer);

class VitEncoderImpl : public torch::nn::Module {
 public:
  explicit VitEncoderImpl(const VitConfig& config);
  // images [B, C, H, W] float in [0, 1] -> patch features [B, num_patches, hidden]. With grad
  // mode off and plain float weights this runs the inference kernel (vit_kernel.h), else eager.
  torch::Tensor forward(const torch::Tensor& images);
  // The eager path always (the kernel's reference in tests).
  torch::Tensor forward_eager(const torch::Tensor& images);
  const VitConfig& config() const { return config_; }
  std::int64_t output_dim() const { return config_.hidden_size; }

  // The parts, read by the inference kernel.
  const torch::nn::Conv2d& patch_embedding() const { return patch_embedding_; }
  const torch::Tensor& position_embedding() const { return position_embedding_; }
  const std::vector<VitLayer>& layers() const { return layers_; }
  const torch::nn::LayerNorm& post_layernorm() const { return post_layernorm_; }

 private:
  void check_images(const torch::Tensor& images) const;  // throws on a wrong shape

  VitConfig config_;
  torch::nn::Conv2d patch_embedding_{nullptr};
  torch::Tensor position_embedding_;  // parameter (learned) or buffer (sinusoidal)
  std::vector<VitLayer> layers_;
  torch::nn::LayerNorm post_layernorm_{nullptr};
};
TORCH_MODULE(VitEncoder);

}  // namespace vla::nn
