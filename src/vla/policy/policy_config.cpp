#include "vla/policy/policy_config.h"

#include "vla/core/error.h"
#include "vla/policy/normalizer.h"

namespace vla::policy {

void PolicyConfig::validate() const {
  if (format_version > kPolicyFormatVersion) {
    throw_bad_config("policy format_version " + std::to_string(format_version) +
                     " is newer than this build reads (" + std::to_string(kPolicyFormatVersion) +
                     ")");
  }
  if (cameras.empty() && !use_instruction && state_dim == 0) {
    throw_bad_config("policy has no inputs: set cameras, use_instruction or state_dim");
  }
  if (image_size <= 0) throw_bad_config("image_size must be positive");
  if (state_dim < 0) throw_bad_config("state_dim must be >= 0");
  if (max_instruction_tokens <= 0) throw_bad_config("max_instruction_tokens must be positive");
  if (vision_encoder == "vit") {
    nn::VitConfig v = vit;
    v.image_size = image_size;
    v.validate();
  } else if (vision_encoder == "resnet") {
    nn::ResNetConfig r = resnet;
    r.image_size = image_size;
    r.validate();
  } else {
    throw_bad_config("vision_encoder must be vit or resnet, got '" + vision_encoder + "'");
  }
  backbone.validate();
  if (head != "flow" && head != "diffusion" && head != "token" && head != "json") {
    throw_bad_config("head must be one of flow, diffusion, token, json; got '" + head + "'");
  }
  if (chunk_size <= 0) throw_bad_config("chunk_size must be positive");
  if (action_dim <= 0) throw_bad_config("action_dim must be positive");
  if (control_dt_s <= 0) throw_bad_config("control_dt_s must be positive");
  if (head == "json" && (chunk_size != 1 || action_dim != 2)) {
    throw_bad_config(
        "the json head emits one (distance, angle) step: set chunk_size 1, action_dim 2");
  }
  parse_norm_mode(resolved_action_normalization());
  expert.validate();
  flow.validate();
  diffusion.validate();
  token.validate();
  json.validate();
  lora.validate();
}

std::string PolicyConfig::resolved_action_normalization() const {
  if (!action_normalization.empty()) return action_normalization;
  if (head == "token") return "quantile";     // OpenVLA's 1st/99th percentile bounds
  if (head == "diffusion") return "min_max";  // [−1, 1], matching the clipped x_0 estimate
  return "mean_std";
}

PolicyConfig PolicyConfig::preset(const std::string& head) {
  PolicyConfig c;
  c.head = head;
  c.vit.image_size = c.image_size;
  c.vit.patch_size = 8;
  c.vit.hidden_size = 128;
  c.vit.num_layers = 2;
  c.vit.num_heads = 4;
  c.vit.intermediate_size = 256;
  c.backbone.hidden_size = 256;
  c.backbone.intermediate_size = 683;
  c.backbone.num_layers = 4;
  c.backbone.num_heads = 4;
  c.backbone.num_kv_heads = 2;
  c.expert.hidden_size = 128;
  c.expert.intermediate_size = 341;
  if (head == "json") {
    c.chunk_size = 1;
    c.action_dim = 2;
    c.json.samples = 10;  // seed 001 §4.5: k = 10 with a majority vote
    c.json.temperature = 0.7;
  }
  c.validate();
  return c;
}

}  // namespace vla::policy
