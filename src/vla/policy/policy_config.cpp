#include "vla/policy/policy_config.h"

#include <cmath>

#include "vla/core/error.h"
#include "vla/policy/heads/registry.h"
#include "vla/policy/normalizer.h"

namespace vla::policy {

namespace {

// Upper bounds on the size-like keys: far above any model this library trains or serves, low
// enough that a typo (an extra digit, 2^40) is a config error and not a failed allocation.
constexpr std::int64_t kMaxImageSize = 1024;
constexpr std::int64_t kMaxCameras = 16;
constexpr std::int64_t kMaxStateDim = 1024;
constexpr std::int64_t kMaxInstructionTokens = 4096;
constexpr std::int64_t kMaxChunkSize = 1024;
constexpr std::int64_t kMaxActionDim = 256;
constexpr std::int64_t kMaxActionTokens = 16384;  // chunk_size × action_dim (token head)
constexpr std::int64_t kMaxVitPatches = 4096;
constexpr std::int64_t kMaxWidth = 16384;     // hidden sizes, ResNet widths
constexpr std::int64_t kMaxMlpWidth = 65536;  // intermediate sizes
constexpr std::int64_t kMaxLayers = 256;
constexpr std::int64_t kMaxHeads = 256;
constexpr std::int64_t kMaxHeadDim = 1024;
constexpr std::int64_t kMaxVocab = std::int64_t{1} << 20;
constexpr std::int64_t kMaxChannels = 16;
constexpr std::int64_t kMaxResNetStages = 8;
constexpr std::int64_t kMaxBlocksPerStage = 64;
constexpr std::int64_t kMaxLoraRank = 4096;
constexpr std::int64_t kMaxLoraExperts = 64;

void at_most(std::int64_t value, std::int64_t limit, const std::string& key) {
  if (value > limit) {
    throw_bad_config("policy." + key + " is " + std::to_string(value) + ", above its limit of " +
                     std::to_string(limit));
  }
}

// The nested encoder, backbone and adapter configs (vla_nn) check signs and divisibility; the
// limits are the policy's, named by their keys in the policy config.
void check_size_limits(const PolicyConfig& c) {
  at_most(c.image_size, kMaxImageSize, "image_size");
  at_most(static_cast<std::int64_t>(c.cameras.size()), kMaxCameras, "cameras (count)");
  at_most(c.state_dim, kMaxStateDim, "state_dim");
  at_most(c.max_instruction_tokens, kMaxInstructionTokens, "max_instruction_tokens");
  at_most(c.chunk_size, kMaxChunkSize, "chunk_size");
  at_most(c.action_dim, kMaxActionDim, "action_dim");
  if (c.chunk_size > 0 && c.action_dim > 0)
    at_most(c.chunk_size * c.action_dim, kMaxActionTokens, "chunk_size × action_dim");

  at_most(c.vit.patch_size, kMaxImageSize, "vit.patch_size");
  at_most(c.vit.channels, kMaxChannels, "vit.channels");
  at_most(c.vit.hidden_size, kMaxWidth, "vit.hidden_size");
  at_most(c.vit.num_layers, kMaxLayers, "vit.num_layers");
  at_most(c.vit.num_heads, kMaxHeads, "vit.num_heads");
  at_most(c.vit.intermediate_size, kMaxMlpWidth, "vit.intermediate_size");
  if (c.vision_encoder == "vit" && c.vit.patch_size > 0 && c.image_size > 0) {
    const std::int64_t side = c.image_size / c.vit.patch_size;
    at_most(side * side, kMaxVitPatches, "vit patches ((image_size / vit.patch_size)²)");
  }

  at_most(c.resnet.channels, kMaxChannels, "resnet.channels");
  at_most(static_cast<std::int64_t>(c.resnet.widths.size()), kMaxResNetStages,
          "resnet.widths (count)");
  for (std::int64_t w : c.resnet.widths) at_most(w, kMaxWidth, "resnet.widths[]");
  at_most(c.resnet.blocks_per_stage, kMaxBlocksPerStage, "resnet.blocks_per_stage");
  at_most(c.resnet.groups, kMaxWidth, "resnet.groups");

  at_most(c.backbone.vocab_size, kMaxVocab, "backbone.vocab_size");
  at_most(c.backbone.hidden_size, kMaxWidth, "backbone.hidden_size");
  at_most(c.backbone.intermediate_size, kMaxMlpWidth, "backbone.intermediate_size");
  at_most(c.backbone.num_layers, kMaxLayers, "backbone.num_hidden_layers");
  at_most(c.backbone.num_heads, kMaxHeads, "backbone.num_attention_heads");
  at_most(c.backbone.num_kv_heads, kMaxHeads, "backbone.num_key_value_heads");
  at_most(c.backbone.head_dim, kMaxHeadDim, "backbone.head_dim");

  at_most(c.expert.hidden_size, kMaxWidth, "expert.hidden_size");
  at_most(c.expert.intermediate_size, kMaxMlpWidth, "expert.intermediate_size");
  at_most(c.expert.num_layers, kMaxLayers, "expert.num_layers");

  at_most(c.lora.rank, kMaxLoraRank, "lora.rank");
  at_most(c.lora.num_experts, kMaxLoraExperts, "lora.num_experts");
  at_most(c.language_lora.rank, kMaxLoraRank, "language_lora.rank");
}

}  // namespace

void PolicyConfig::validate() const {
  if (format_version > kPolicyFormatVersion) {
    throw_bad_config("policy format_version " + std::to_string(format_version) +
                     " is newer than this build reads (" + std::to_string(kPolicyFormatVersion) +
                     ")");
  }
  if (cameras.empty() && !use_instruction && state_dim == 0 && !use_audio) {
    throw_bad_config("policy has no inputs: set cameras, use_instruction, state_dim or use_audio");
  }
  if (use_audio) {
    audio_encoder.validate();
    audio_prefix.validate();
    if (!(audio_window_s > 0.05 && audio_window_s <= 30.0)) {
      throw_bad_config("audio_window_s must be in (0.05, 30], got " +
                       std::to_string(audio_window_s));
    }
  }
  check_size_limits(*this);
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
  const HeadDescription& described = describe_head(head);  // throws naming the known heads
  if (chunk_size <= 0) throw_bad_config("chunk_size must be positive");
  if (action_dim <= 0) throw_bad_config("action_dim must be positive");
  if (control_dt_s <= 0) throw_bad_config("control_dt_s must be positive");
  if (described.emits_commands && (chunk_size != 1 || action_dim != 2)) {
    throw_bad_config("the " + head +
                     " head emits one (distance, angle) step: set chunk_size 1, action_dim 2");
  }
  parse_norm_mode(resolved_action_normalization());
  expert.validate();
  if (latent_queries < 0 || latent_queries > 1024) {
    throw_bad_config("latent_queries must be in [0, 1024], got " + std::to_string(latent_queries));
  }
  if (expert_film && (latent_queries == 0 || cameras.empty())) {
    throw_bad_config(
        "expert_film modulates camera tokens by the latent actions: it needs "
        "latent_queries > 0 and at least one camera");
  }
  if (aux_state_dims < 0 || aux_state_dims > kMaxStateDim) {
    throw_bad_config("aux_state_dims must be in [0, " + std::to_string(kMaxStateDim) + "], got " +
                     std::to_string(aux_state_dims));
  }
  if (aux_token && aux_state_dims == 0) {
    throw_bad_config(
        "aux_token feeds the auxiliary readout's prediction to the policy: it needs "
        "aux_state_dims > 0");
  }
  if (aux_state_dims > 0 && cameras.empty()) {
    throw_bad_config("aux_state_dims are predicted from the camera tokens: it needs a camera");
  }
  if (!(aux_weight >= 0) || !std::isfinite(aux_weight)) {
    throw_bad_config("aux_weight must be a finite number >= 0");
  }
  for (const std::int64_t d : relative_action_dims) {
    if (describe_head(head).emits_commands) {
      throw_bad_config("relative_action_dims: the " + head + " head emits commands, not actions");
    }
    if (d < 0 || d >= action_dim || d >= state_dim) {
      throw_bad_config("relative_action_dims: " + std::to_string(d) +
                       " is not an index of both the actions (action_dim " +
                       std::to_string(action_dim) + ") and the state (state_dim " +
                       std::to_string(state_dim) + ")");
    }
  }
  if (latent_queries > 0 && head != "flow" && head != "diffusion") {
    throw_bad_config(
        "latent_queries feed the action expert: they need head flow or diffusion, not " + head);
  }
  flow.validate();
  diffusion.validate();
  token.validate();
  json.validate();
  lora.validate();
  language_lora.validate();
  if (language_lora.enabled() && (!lora.enabled() || lora.num_experts != 1)) {
    throw_bad_config("language_lora goes beside a plain action adapter: set lora (one expert)");
  }
}

std::string PolicyConfig::resolved_action_normalization() const {
  if (!action_normalization.empty()) return action_normalization;
  return describe_head(head).default_action_normalization;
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
  if (describe_head(head).emits_commands) {
    c.chunk_size = 1;
    c.action_dim = 2;
    c.json.samples = 10;  // seed 001 §4.5: k = 10 with a majority vote
    c.json.temperature = 0.7;
  }
  c.validate();
  return c;
}

}  // namespace vla::policy
