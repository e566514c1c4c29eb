#include "vla/nn/vit.h"

#include <cmath>

#include "vla/core/error.h"
#include "vla/core/rng_torch.h"
#include "vla/nn/vit_kernel.h"

namespace vla::nn {

void VitConfig::validate() const {
  if (image_size <= 0 || patch_size <= 0 || image_size % patch_size != 0) {
    throw_bad_config("vision.image_size (" + std::to_string(image_size) +
                     ") must be a positive multiple of vision.patch_size (" +
                     std::to_string(patch_size) + ")");
  }
  if (hidden_size <= 0 || num_heads <= 0 || hidden_size % num_heads != 0) {
    throw_bad_config("vision.hidden_size must be a positive multiple of vision.num_heads");
  }
  if (num_layers < 0 || intermediate_size <= 0)
    throw_bad_config("vision.num_layers/intermediate_size invalid");
  if (positions != "learned" && positions != "sinusoidal") {
    throw_bad_config("vision.positions must be learned or sinusoidal, got '" + positions + "'");
  }
  if (positions == "sinusoidal" && hidden_size % 4 != 0) {
    throw_bad_config("vision.hidden_size must be divisible by 4 for sinusoidal positions");
  }
}

torch::Tensor sinusoidal_positions_2d(std::int64_t grid, std::int64_t dim) {
  const std::int64_t quarter = dim / 4;
  torch::Tensor omega = 1.0 / torch::pow(10000.0, torch::arange(quarter, torch::kFloat) / quarter);
  torch::Tensor coords = torch::arange(grid, torch::kFloat);
  torch::Tensor yy = coords.repeat_interleave(grid);  // row index per patch
  torch::Tensor xx = coords.repeat({grid});
  auto enc = [&](const torch::Tensor& p) {
    torch::Tensor a = p.unsqueeze(1) * omega.unsqueeze(0);
    return torch::cat({torch::sin(a), torch::cos(a)}, 1);
  };
  return torch::cat({enc(yy), enc(xx)}, 1);  // [grid², dim]
}

VitMlpImpl::VitMlpImpl(std::int64_t hidden, std::int64_t intermediate) {
  fc1 = register_module("fc1", Linear(hidden, intermediate));
  fc2 = register_module("fc2", Linear(intermediate, hidden));
}

torch::Tensor VitMlpImpl::forward(const torch::Tensor& x) {
  return fc2->forward(torch::gelu(fc1->forward(x), "tanh"));
}

VitLayerImpl::VitLayerImpl(const VitConfig& c) {
  AttentionOptions a;
  a.hidden_size = c.hidden_size;
  a.num_heads = c.num_heads;
  a.num_kv_heads = c.num_heads;
  a.use_rope = false;
  a.bias = true;
  layer_norm1 = register_module("layer_norm1",
                                torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.hidden_size})));
  self_attn = register_module("self_attn", Attention(a));
  layer_norm2 = register_module("layer_norm2",
                                torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.hidden_size})));
  mlp = register_module("mlp", VitMlp(c.hidden_size, c.intermediate_size));
}

torch::Tensor VitLayerImpl::forward(const torch::Tensor& x) {
  torch::Tensor h = x + self_attn->forward(layer_norm1->forward(x), {}, nullptr, {}, nullptr);
  return h + mlp->forward(layer_norm2->forward(h));
}

VitEncoderImpl::VitEncoderImpl(const VitConfig& config) : config_(config) {
  config_.validate();
  auto embeddings = register_module("embeddings", std::make_shared<torch::nn::Module>());
  patch_embedding_ = embeddings->register_module(
      "patch_embedding",
      torch::nn::Conv2d(
          torch::nn::Conv2dOptions(config_.channels, config_.hidden_size, config_.patch_size)
              .stride(config_.patch_size)));
  const std::int64_t grid = config_.image_size / config_.patch_size;
  if (config_.positions == "learned") {
    position_embedding_ = embeddings->register_parameter(
        "position_embedding",
        torch::randn({config_.num_patches(), config_.hidden_size}, scoped_torch_generator()) *
            0.02);
  } else {
    position_embedding_ = embeddings->register_buffer(
        "position_embedding", sinusoidal_positions_2d(grid, config_.hidden_size));
  }
  auto encoder = register_module("encoder", std::make_shared<torch::nn::Module>());
  auto list = encoder->register_module("layers", torch::nn::ModuleList());
  for (std::int64_t i = 0; i < config_.num_layers; ++i) {
    layers_.push_back(VitLayer(config_));
    list->push_back(layers_.back());
  }
  post_layernorm_ = register_module(
      "post_layernorm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({config_.hidden_size})));
}

void VitEncoderImpl::check_images(const torch::Tensor& images) const {
  if (images.dim() != 4 || images.size(1) != config_.channels ||
      images.size(2) != config_.image_size || images.size(3) != config_.image_size) {
    throw_invalid_argument("ViT expects images [B, " + std::to_string(config_.channels) + ", " +
                           std::to_string(config_.image_size) + ", " +
                           std::to_string(config_.image_size) + "], got " +
                           c10::str(images.sizes()));
  }
}

torch::Tensor VitEncoderImpl::forward(const torch::Tensor& images) {
  if (!vit_kernel_supports(*this, images)) return forward_eager(images);  // checks the shape
  check_images(images);
  return vit_forward_kernel(*this, images);
}

torch::Tensor VitEncoderImpl::forward_eager(const torch::Tensor& images) {
  check_images(images);
  // [0, 1] pixels -> [-1, 1], SigLIP's normalisation.
  torch::Tensor x = patch_embedding_->forward(images * 2.0 - 1.0);  // [B, C, g, g]
  x = x.flatten(2).transpose(1, 2) + position_embedding_;           // [B, N, C]
  for (auto& layer : layers_) x = layer->forward(x);
  return post_layernorm_->forward(x);
}

}  // namespace vla::nn
