// PolicyConfig: everything needed to build a Policy's modules, saved as config.json next to the
// weights and embedded as `policy:` in training configs. Plain struct with defaults (the default
// is a small flow-matching VLA that trains on 2 CPU cores in minutes; docs/models.md lists
// parameter counts), one visit() field list (YAML and JSON through vla/core/config*.h) and one
// validate().
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vla/nn/audio_encoder.h"
#include "vla/nn/audio_prefix.h"
#include "vla/nn/llama.h"
#include "vla/nn/lora.h"
#include "vla/nn/resnet.h"
#include "vla/nn/vit.h"
#include "vla/policy/heads/action_expert.h"
#include "vla/policy/heads/diffusion_head.h"
#include "vla/policy/heads/flow_head.h"
#include "vla/policy/heads/json_head.h"
#include "vla/policy/heads/token_head.h"

namespace vla::policy {

inline constexpr int kPolicyFormatVersion = 1;

struct PolicyConfig {
  int format_version = kPolicyFormatVersion;  // of config.json; newer than this build → error

  // Inputs.
  std::vector<std::string> cameras = {"front"};  // Observation::images keys, in prefix order
  std::int64_t image_size = 64;                  // images are resized to image_size²
  std::int64_t state_dim = 0;                    // 0 = no proprioception input
  bool use_instruction = true;
  std::int64_t max_instruction_tokens = 32;  // longer instructions are truncated
  // Sound (seed 003): Observation::audio's last audio_window_s seconds through the audio encoder
  // and the audio prefix into the backbone's token space, after the camera tokens. Off by
  // default; a recipe usually transfers both (and the backbone) from `vla audio align`.
  bool use_audio = false;
  double audio_window_s = 1.0;
  nn::AudioEncoderConfig audio_encoder;
  nn::AudioPrefixConfig audio_prefix;

  // Encoders and backbone.
  std::string vision_encoder = "vit";  // "vit" | "resnet"
  nn::VitConfig vit;                   // image_size is taken from above
  nn::ResNetConfig resnet;
  nn::LlamaConfig backbone;  // vocab_size grows to the tokenizer's if smaller

  // Head.
  std::string head = "flow";         // "flow" | "diffusion" | "token" | "json"
  std::int64_t chunk_size = 16;      // H
  std::int64_t action_dim = 7;       // D
  double control_dt_s = 0.1;         // spacing of actions within a chunk
  std::string action_normalization;  // "" = the head's default (token: quantile,
                                     // diffusion: min_max, flow: mean_std)
  // Action dims the model predicts relative to the observation's state at the same index (joint
  // targets minus the measured joints, as π0 and LeRobot's delta joint actions do): the head
  // learns where to go from here instead of copying the state, which an absolute target mostly
  // is. act() adds the state back, so callers always get absolute actions. Empty = none.
  std::vector<std::int64_t> relative_action_dims;
  ExpertConfig expert;
  // Latent action queries (InstructVLA, seed 002): K learned tokens appended to the prefix after
  // the instruction. The backbone reads them with everything else; the action expert (flow and
  // diffusion heads) then reads only their final hidden states, the latent actions
  // (Policy::encode_prefix), so every action passes through these K vectors, and a language
  // loss on the same prefix (motion descriptions, data kind `motion`) shapes them.
  // 0 = off: the expert reads the whole prefix's per-layer keys/values.
  std::int64_t latent_queries = 0;
  // With latent queries: the expert also reads the camera tokens (the vision encoder's projected
  // features, before the backbone) FiLM-modulated by the mean latent action, InstructVLA's
  // "visual features conditioned on latent actions" (nn/film.h, identity at init). Off: the
  // latent actions alone.
  bool expert_film = false;
  // Privileged auxiliary targets (training only): an observation may carry this many more state
  // values after its state_dim inputs. The policy never reads them; it predicts them from its
  // camera tokens (aux_queries learned queries attention-pool the tokens, then an MLP), and
  // aux_weight × the MSE of that prediction (normalized targets) joins the action loss. With the
  // tabletop's privileged_state (object and target positions) it is meant to teach the vision
  // encoder to find the objects; act() needs no such values.
  std::int64_t aux_state_dims = 0;
  double aux_weight = 1.0;
  // With aux_state_dims: the readout's prediction (normalized units, gradient stopped, so only
  // the auxiliary loss trains the readout) also enters the prefix as one token after the camera
  // tokens (aux_proj), so the action pathway reads the estimated positions directly instead of
  // having to find them in the camera tokens again.
  bool aux_token = false;
  FlowConfig flow;
  DiffusionConfig diffusion;
  TokenConfig token;
  JsonHeadConfig json;

  // Adapters (seed 001 Table 4.2): rank 0 = none. Set by Policy::enable_lora (a training stage)
  // or here; load() re-creates them so adapter weights round-trip.
  nn::LoraConfig lora = nn::LoraConfig::disabled();
  // InstructVLA stage 2 (nn::add_language_lora): a language adapter and a per-token gate beside
  // each action adapter of `lora`; set by Policy::enable_language_lora, re-created by load().
  nn::LoraConfig language_lora = nn::LoraConfig::disabled();

  template <class V>
  void visit(V& v) {
    v("format_version", format_version);
    v("cameras", cameras);
    v("image_size", image_size);
    v("state_dim", state_dim);
    v("use_instruction", use_instruction);
    v("max_instruction_tokens", max_instruction_tokens);
    v("use_audio", use_audio);
    v("audio_window_s", audio_window_s);
    v("audio_encoder", audio_encoder);
    v("audio_prefix", audio_prefix);
    v("vision_encoder", vision_encoder);
    v("vit", vit);
    v("resnet", resnet);
    v("backbone", backbone);
    v("head", head);
    v("chunk_size", chunk_size);
    v("action_dim", action_dim);
    v("control_dt_s", control_dt_s);
    v("action_normalization", action_normalization);
    v("relative_action_dims", relative_action_dims);
    v("expert", expert);
    v("latent_queries", latent_queries);
    v("expert_film", expert_film);
    v("aux_state_dims", aux_state_dims);
    v("aux_weight", aux_weight);
    v("aux_token", aux_token);
    v("flow", flow);
    v("diffusion", diffusion);
    v("token", token);
    v("json", json);
    v("lora", lora);
    v("language_lora", language_lora);
  }

  void validate() const;  // throws kBadConfig naming the field
  std::string resolved_action_normalization() const;

  // The built-in small configs: "flow", "diffusion", "token", "json" (json: 1-step, 2-D).
  static PolicyConfig preset(const std::string& head);
};

}  // namespace vla::policy
