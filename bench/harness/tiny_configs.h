// The tiny policy configs (random weights, seconds to build and run) shared by tests/policy,
// tests/bench and `vla bench --quick`: one source, so the policy tests and the benchmark's CI
// run shrink the model the same way. Header-only; depends on the policy config only.
//
//   tiny_policy_config(head)  the policy tests' preset: 16² images, 32-wide backbone (vocab 300)
//   tiny_config(head)         the benchmark's: 32² images, 64-wide backbone, greedy decoding
//   tiny_tabletop_config()    tiny_config("flow") shaped like the tabletop arm (2 cameras, 7-D)
#pragma once

#include <cstdint>
#include <string>

#include "vla/nn/llama.h"
#include "vla/policy/policy_config.h"

namespace vla::bench {

// A 2-layer backbone of width `hidden` (4 heads, 2 kv heads, MLP 2×).
inline nn::LlamaConfig tiny_backbone(std::int64_t vocab = 300, std::int64_t hidden = 32) {
  nn::LlamaConfig c;
  c.vocab_size = vocab;
  c.hidden_size = hidden;
  c.intermediate_size = 2 * hidden;
  c.num_layers = 2;
  c.num_heads = 4;
  c.num_kv_heads = 2;
  return c;
}

// One 32-wide ViT layer over 8-pixel patches.
inline void set_tiny_vit(policy::PolicyConfig& c) {
  c.vit.patch_size = 8;
  c.vit.hidden_size = 32;
  c.vit.num_layers = 1;
  c.vit.num_heads = 2;
  c.vit.intermediate_size = 64;
}

// PolicyConfig::preset(head) shrunk to 16×16 images and tiny_backbone() (trains in seconds).
// Continuous heads: [4, 2] chunks (a twist [v, ω] per step); json: the preset's H = 1, D = 2.
inline policy::PolicyConfig tiny_policy_config(const std::string& head) {
  policy::PolicyConfig c = policy::PolicyConfig::preset(head);
  c.image_size = 16;
  c.vit.image_size = 16;
  set_tiny_vit(c);
  c.backbone = tiny_backbone(300);
  c.max_instruction_tokens = 16;
  c.expert.hidden_size = 32;
  c.expert.intermediate_size = 64;
  if (head != "json") {
    c.chunk_size = 4;
    c.action_dim = 2;
  }
  return c;
}

// A tiny config of `head` ("flow", "diffusion", "token", "json"): 32² images, 2-layer 64-wide
// backbone, chunk 4 × 2 (json: 1 × 2). Token head greedy (temperature 0) so it is deterministic.
inline policy::PolicyConfig tiny_config(const std::string& head) {
  policy::PolicyConfig c;
  c.head = head;
  c.image_size = 32;
  c.state_dim = head == "json" ? 0 : 3;
  set_tiny_vit(c);
  const nn::LlamaConfig b = tiny_backbone(c.backbone.vocab_size, 64);
  c.backbone.hidden_size = b.hidden_size;
  c.backbone.intermediate_size = b.intermediate_size;
  c.backbone.num_layers = b.num_layers;
  c.backbone.num_heads = b.num_heads;
  c.backbone.num_kv_heads = b.num_kv_heads;
  c.expert.hidden_size = 48;
  c.expert.intermediate_size = 96;
  c.chunk_size = head == "json" ? 1 : 4;
  c.action_dim = 2;
  c.flow.steps = 10;
  c.diffusion.sample_steps = 5;
  c.token.temperature = 0.0;
  c.json.samples = 1;
  c.json.temperature = 0.0;
  c.validate();
  return c;
}

// configs/tabletop_flow.yaml's shape at tiny size: cameras overhead + front, state 7, 4 × 7.
inline policy::PolicyConfig tiny_tabletop_config() {
  policy::PolicyConfig c = tiny_config("flow");
  c.cameras = {"overhead", "front"};
  c.state_dim = 7;
  c.action_dim = 7;
  c.validate();
  return c;
}

}  // namespace vla::bench
