// Policy: a VLA assembled from a PolicyConfig — vision encoder (ViT or ResNet) + MLP projector
// per camera, optional state token, instruction tokens, a Llama-style backbone over that prefix,
// and one action head. act(Observation) returns an ActionChunk (and, for the JSON head, the
// command).
//
// Prefix layout (all one bidirectional block, padding masked):
// [camera tokens…][aux token (aux_token)][audio tokens (use_audio)][state][text]
// [latent action queries (K > 0)].
// The prefix is encoded once per act() call into a KV cache; the head reads only that cache.
//
// A loaded Policy is immutable and may be shared by threads: act() takes the per-episode state
// (its RNG) as an argument. Training code uses model() and loss().
//
// Checkpoint directory (save/load):
//   config.json          the PolicyConfig with its format_version
//   model.safetensors    every parameter and buffer by name (normalizer statistics included);
//                        metadata: format "libvla-policy", format_version
//   tokenizer.json       the instruction tokenizer (Hugging Face format)
//   normalization.json   the action/state statistics again, readable
// load() is strict: missing, unexpected or mis-shaped tensors are reported by name.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vla/core/observation.h"
#include "vla/nn/film.h"
#include "vla/nn/linear.h"
#include "vla/nn/llama.h"
#include "vla/nn/lora.h"
#include "vla/nn/projector.h"
#include "vla/policy/action_chunk.h"
#include "vla/policy/heads/action_head.h"
#include "vla/policy/json_command.h"
#include "vla/policy/normalizer.h"
#include "vla/policy/policy_config.h"
#include "vla/policy/thinking.h"
#include "vla/text/tokenizer.h"

namespace vla::policy {

// A training/inference batch in model units. Images [B, N_cam, 3, S, S] float in [0, 1];
// state [B, D_s] raw (undefined when state_dim == 0); text_ids [B, T] int64 with text_valid
// [B, T] bool; actions [B, H, D] raw (continuous heads); command_ids [B, T'] int64 padded −1
// (JSON head); answer_ids [B, T''] int64 padded −1, newline-terminated (caption / QA text);
// audio [B, N] float, the last audio_window_s at the encoder's rate (use_audio only);
// audio_frames [B, T', D], when set, the audio encoder's frames of `audio` computed beforehand (a
// trainer's cache of a frozen encoder, train/audio_frame_cache.h): the prefix then reads them
// instead of running the encoder.
struct PolicyBatch {
  torch::Tensor images, state, text_ids, text_valid, actions, command_ids, answer_ids, audio;
  torch::Tensor audio_frames;
  torch::Tensor aux_targets;  // [B, aux_state_dims] when every observation carried them
};

// Per-episode mutable state: the sampling RNG (same seed, same actions) and, when the episode
// thinks before it acts (thinking.h), the cached response and the call that wrote it.
struct EpisodeState {
  at::Generator generator;
  std::int64_t calls = 0;
  ThinkingOptions thinking;
  std::string thought;
  std::int64_t thought_call = -1;
  std::shared_ptr<const HeadContext> latent;  // thinking.latent_every > 1: the cached prefix
  std::int64_t latent_call = -1;
};

struct PolicyOutput {
  ActionChunk chunk;
  std::optional<JsonCommand> command;  // JSON head only
  std::string command_text;            // JSON head only
  std::string thought;                 // the response the actions read (thinking only)
  bool thought_fresh = false;          // written by this call, not the cache
};

// Learned queries of the auxiliary-target readout (PolicyConfig::aux_state_dims): a few soft
// "where" poolings of the camera tokens (the tabletop's targets name two places).
inline constexpr std::int64_t kAuxQueries = 4;

class PolicyModelImpl : public torch::nn::Module {
 public:
  PolicyModelImpl(const PolicyConfig& config, std::shared_ptr<const text::Tokenizer> tokenizer);
  std::shared_ptr<torch::nn::Module> vision;
  nn::Projector projector{nullptr};
  torch::Tensor camera_embed;  // [N_cam, W]
  nn::Linear state_proj{nullptr};
  nn::AudioEncoder audio_encoder{nullptr};  // use_audio only
  nn::AudioPrefix audio_prefix{nullptr};
  nn::LlamaForCausalLM backbone{nullptr};
  std::shared_ptr<ActionHead> head;
  torch::Tensor answer_begin;     // [W] start of a free-text answer (captioning / QA)
  torch::Tensor latent_queries;   // [K, W] (PolicyConfig::latent_queries); undefined for K = 0
  nn::Film expert_film{nullptr};  // PolicyConfig::expert_film only
  Normalizer action_normalizer{nullptr}, state_normalizer{nullptr};
  // PolicyConfig::aux_state_dims > 0 only: the readout of the privileged auxiliary targets.
  torch::Tensor aux_queries;  // [kAuxQueries, W]
  nn::Projector aux_head{nullptr};
  Normalizer aux_normalizer{nullptr};
  torch::nn::Linear aux_proj{nullptr};  // PolicyConfig::aux_token: the prediction as a token
};
TORCH_MODULE(PolicyModel);

class Policy {
 public:
  // `tokenizer_json`: the text of a Hugging Face tokenizer.json (vla::text); empty is allowed
  // only when the config uses no instruction and no JSON head.
  static std::shared_ptr<Policy> create(PolicyConfig config, const std::string& tokenizer_json,
                                        std::uint64_t seed = 0);
  static std::shared_ptr<const Policy> load(const std::filesystem::path& dir);
  // load() for a trainer that goes on changing the weights (resume, init): the caller owns the
  // only reference, in eval mode as load() leaves it.
  static std::shared_ptr<Policy> load_for_training(const std::filesystem::path& dir);
  void save(const std::filesystem::path& dir) const;

  // `thinking`: think before acting in this episode (thinking.h); refused (invalid argument)
  // for a policy without a tokenizer or with the JSON head, whose text is its action.
  EpisodeState new_episode(std::uint64_t seed, const ThinkingOptions& thinking = {}) const;
  PolicyOutput act(const Observation& observation, EpisodeState& state) const;

  // Batches observations (+ optional raw action chunks [H, D] / command texts) for training.
  PolicyBatch make_batch(const std::vector<Observation>& observations,
                         const std::vector<torch::Tensor>& actions = {},
                         const std::vector<std::string>& commands = {}) const;
  // The context the action head reads. need_hidden = false: the caller reads only prefix_kv
  // (see forward_embeds); ctx.prefix may then be undefined. With latent action queries
  // (PolicyConfig::latent_queries = K) it is the K latent actions: their final hidden states
  // C [B, K, W] (with expert_film followed by the camera tokens FiLM-modulated by mean(C)) as the
  // prefix, and per backbone layer the keys/values that layer's norm and k/v projections make of
  // it. Text (text_loss, answer) reads the whole prefix.
  // `camera_tokens`, when given, receives the camera tokens (encode_tokens).
  HeadContext encode_prefix(const PolicyBatch& batch, bool need_hidden = true,
                            torch::Tensor* camera_tokens = nullptr) const;
  // The camera tokens [B, N·P, W] of batch.images (the vision encoder, its projector and the
  // camera embeddings): what encode_prefix puts first, and what the auxiliary readout reads.
  torch::Tensor camera_tokens(const PolicyBatch& batch) const;
  // PolicyConfig::aux_state_dims: the prediction of the auxiliary targets from camera tokens
  // [B, P, W] (normalized units), and its MSE against batch.aux_targets.
  torch::Tensor predict_aux(const torch::Tensor& camera_tokens) const;
  // The auxiliary readout of batch.images in the targets' own units [B, aux_state_dims] (what
  // validation and the suite compare with the targets the observations carry).
  torch::Tensor estimate_aux(const PolicyBatch& batch) const;
  torch::Tensor aux_loss(const torch::Tensor& camera_tokens, const torch::Tensor& targets) const;
  // Scalar, differentiable. `generator`: the noise of flow/diffusion heads and LoRA dropout
  // (nullopt: libtorch's default generator).
  torch::Tensor loss(const PolicyBatch& batch,
                     c10::optional<at::Generator> generator = c10::nullopt) const;

  // Vision-language skills of the backbone (VLM pretraining, co-training, forgetting checks):
  // the observation's instruction is the question, the answer is free text the LM writes after
  // the prefix. Any head; needs a tokenizer. Caption / QA sets record no robot state: an
  // observation without one reads the state normalizer's mean (a "typical" pose) when the policy
  // takes proprioception.
  PolicyBatch make_text_batch(const std::vector<Observation>& observations,
                              const std::vector<std::string>& answers) const;
  torch::Tensor text_loss(const PolicyBatch& batch,
                          c10::optional<at::Generator> generator = c10::nullopt) const;
  std::string answer(const Observation& observation, std::int64_t max_tokens = 48) const;

  // Attaches LoRA adapters (freezing everything else) and records them in the config, so
  // save()/load() round-trip the adapter weights. Returns the adapted layer paths.
  std::vector<std::string> enable_lora(const nn::LoraConfig& lora, std::uint64_t seed = 0);
  // InstructVLA stage 2: language adapters and gates beside the action adapters
  // (nn::add_language_lora); everything else frozen; recorded in the config likewise.
  std::vector<std::string> enable_language_lora(const nn::LoraConfig& lora, std::uint64_t seed = 0);
  // Fits the action (and state) normalizers to raw samples [N, H, D] / [N, D_s]; states with
  // D_s + aux_state_dims columns also fit the auxiliary targets' normalizer.
  void fit_normalizers(const torch::Tensor& actions, const torch::Tensor& states = {});

  const PolicyConfig& config() const { return config_; }
  PolicyModel model() const { return model_; }
  // The audio encoder's frames for audio [B, N] (use_audio only): [B, T', D].
  torch::Tensor encode_audio(const torch::Tensor& audio) const;
  // use_audio and no audio-encoder parameter requires a gradient: the frames of a clip never
  // change while training, so a trainer may compute them once (train/audio_frame_cache.h).
  bool audio_encoder_frozen() const;
  const text::Tokenizer* tokenizer() const { return tokenizer_.get(); }
  nn::ParameterReport parameters() const { return nn::parameter_report(*model_); }
  // Named tensors exactly as saved.
  std::vector<std::pair<std::string, torch::Tensor>> state_tensors() const;

 private:
  Policy() = default;
  // `observations` with the state normalizer's mean as the state of those that have none.
  std::vector<Observation> with_typical_state(std::vector<Observation> observations) const;
  // Every prefix token through the backbone (the layout above): what text decoding reads.
  // `camera_tokens`, when given, receives the camera tokens as they entered the backbone
  // [B, N_cam·P, W] (undefined without cameras).
  HeadContext encode_tokens(const PolicyBatch& batch, bool need_hidden = true,
                            torch::Tensor* camera_tokens = nullptr) const;
  // The action head's context of latent action queries, from the full prefix (encode_prefix):
  // the K latent actions, then (expert_film) the FiLM-modulated camera tokens.
  HeadContext latent_action_context(const HeadContext& full,
                                    const torch::Tensor& camera_tokens) const;
  // Observation::audio of each observation as [B, N] at the encoder's rate (make_batch).
  torch::Tensor audio_batch(const std::vector<Observation>& observations) const;
  PolicyConfig config_;
  std::string tokenizer_json_;
  std::shared_ptr<const text::Tokenizer> tokenizer_;
  PolicyModel model_{nullptr};
};

}  // namespace vla::policy
