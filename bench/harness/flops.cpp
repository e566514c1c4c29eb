#include "harness/flops.h"

namespace vla::bench {
namespace {

// One decoder block (Llama-style) over t query tokens attending to s keys.
double decoder_block(double t, double s, double width, double heads, double kv_heads, double dh,
                     double intermediate) {
  const double proj = 2 * t * width * (heads * dh + 2 * kv_heads * dh) + 2 * t * heads * dh * width;
  const double attn = 2 * 2 * t * s * heads * dh;  // scores and weighted values
  const double mlp = 3 * 2 * t * width * intermediate;
  return proj + attn + mlp;
}

}  // namespace

FlopCount flop_count(const policy::PolicyConfig& c, std::int64_t prefix_tokens) {
  FlopCount f;
  const double w = static_cast<double>(c.backbone.hidden_size);
  const auto n_cam = static_cast<double>(c.cameras.size());
  if (n_cam > 0 && c.vision_encoder == "vit") {
    nn::VitConfig v = c.vit;
    v.image_size = c.image_size;
    const double n = static_cast<double>(v.num_patches());
    const double h = static_cast<double>(v.hidden_size);
    const double p = static_cast<double>(v.patch_size);
    double one = 2 * n * (static_cast<double>(v.channels) * p * p) * h;  // patch embedding
    for (std::int64_t i = 0; i < v.num_layers; ++i) {
      one += 2 * n * h * h * 4 + 2 * 2 * n * n * h +
             2 * 2 * n * h * static_cast<double>(v.intermediate_size);
    }
    one += 2 * n * h * w + 2 * n * w * w;  // projector
    f.vision = n_cam * one;
  }
  const auto& b = c.backbone;
  const double dh = static_cast<double>(b.attention().resolved_head_dim());
  const double pt = static_cast<double>(prefix_tokens);
  for (std::int64_t i = 0; i < b.num_layers; ++i) {
    f.backbone += decoder_block(pt, pt, w, static_cast<double>(b.num_heads),
                                static_cast<double>(b.num_kv_heads), dh,
                                static_cast<double>(b.intermediate_size));
  }
  if (c.head == "flow" || c.head == "diffusion") {
    const double we = static_cast<double>(c.expert.hidden_size);
    const double h = static_cast<double>(c.chunk_size);
    const double d = static_cast<double>(c.action_dim);
    const std::int64_t layers = c.expert.num_layers ? c.expert.num_layers : b.num_layers;
    f.expert_step = 2 * h * d * we + 2 * h * 2 * we * we + 2 * h * we * we + 2 * h * we * d;
    for (std::int64_t i = 0; i < layers; ++i) {
      f.expert_step += decoder_block(h, pt + h, we, static_cast<double>(b.num_heads),
                                     static_cast<double>(b.num_kv_heads), dh,
                                     static_cast<double>(c.expert.intermediate_size));
    }
  }
  return f;
}

}  // namespace vla::bench
