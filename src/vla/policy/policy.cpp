#include "vla/policy/policy.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <set>

#include "vla/audio/resample.h"
#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/image_torch.h"
#include "vla/core/rng.h"
#include "vla/core/rng_torch.h"
#include "vla/core/safetensors_torch.h"
#include "vla/nn/attention_mask.h"
#include "vla/nn/resnet.h"
#include "vla/nn/vit.h"
#include "vla/policy/heads/json_head.h"
#include "vla/policy/heads/registry.h"
#include "vla/policy/normalization_file.h"
#include "vla/policy/text_decoding.h"
#include "vla/text/hf_tokenizer.h"

namespace vla::policy {

PolicyModelImpl::PolicyModelImpl(const PolicyConfig& c,
                                 std::shared_ptr<const text::Tokenizer> tokenizer) {
  const std::int64_t w = c.backbone.hidden_size;
  if (!c.cameras.empty()) {
    std::int64_t feat = 0;
    if (c.vision_encoder == "vit") {
      nn::VitConfig v = c.vit;
      v.image_size = c.image_size;
      auto enc = nn::VitEncoder(v);
      feat = enc->output_dim();
      vision = register_module("vision", enc.ptr());
    } else {
      nn::ResNetConfig r = c.resnet;
      r.image_size = c.image_size;
      auto enc = nn::ResNetEncoder(r);
      feat = enc->output_dim();
      vision = register_module("vision", enc.ptr());
    }
    projector = register_module("projector", nn::Projector(feat, w));
    camera_embed = register_parameter(
        "camera_embed",
        torch::randn({static_cast<std::int64_t>(c.cameras.size()), w}, scoped_torch_generator()) *
            0.02);
  }
  if (c.state_dim > 0) {
    state_proj = register_module("state_proj", nn::Linear(c.state_dim, w));
    state_normalizer =
        register_module("state_normalizer", Normalizer(c.state_dim, NormMode::kMeanStd));
  }
  if (c.use_audio) {
    audio_encoder = register_module("audio_encoder", nn::AudioEncoder(c.audio_encoder));
    audio_prefix = register_module("audio_prefix",
                                   nn::AudioPrefix(c.audio_prefix, c.audio_encoder.embed_dim, w));
  }
  backbone = register_module("backbone", nn::LlamaForCausalLM(c.backbone));
  head = register_module("head", make_head(c, std::move(tokenizer)));
  answer_begin =
      register_parameter("answer_begin", torch::randn({w}, scoped_torch_generator()) * 0.02);
  if (c.latent_queries > 0) {
    latent_queries = register_parameter(
        "latent_queries", torch::randn({c.latent_queries, w}, scoped_torch_generator()) * 0.02);
  }
  if (c.expert_film) expert_film = register_module("expert_film", nn::Film(w, w));
  if (c.aux_state_dims > 0) {
    aux_queries = register_parameter(
        "aux_queries", torch::randn({kAuxQueries, w}, scoped_torch_generator()) * 0.02);
    aux_head = register_module("aux_head", nn::Projector(kAuxQueries * w, c.aux_state_dims, w));
    aux_normalizer =
        register_module("aux_normalizer", Normalizer(c.aux_state_dims, NormMode::kMeanStd));
    if (c.aux_token) aux_proj = register_module("aux_proj", torch::nn::Linear(c.aux_state_dims, w));
  }
  action_normalizer =
      register_module("action_normalizer",
                      Normalizer(c.action_dim, parse_norm_mode(c.resolved_action_normalization())));
}

std::shared_ptr<Policy> Policy::create(PolicyConfig config, const std::string& tokenizer_json,
                                       std::uint64_t seed) {
  std::shared_ptr<Policy> p(new Policy());
  if (!tokenizer_json.empty()) {
    p->tokenizer_ =
        std::shared_ptr<const text::Tokenizer>(text::HfTokenizer::from_json(tokenizer_json));
    p->tokenizer_json_ = tokenizer_json;
    const auto v = static_cast<std::int64_t>(p->tokenizer_->vocab_size());
    if (config.backbone.vocab_size < v) config.backbone.vocab_size = v;
  } else if (config.use_instruction || describe_head(config.head).emits_commands) {
    throw_invalid_argument(
        "policy: this config reads instructions or writes commands; give it a tokenizer.json");
  }
  config.action_normalization = config.resolved_action_normalization();
  config.validate();
  p->config_ = config;
  p->config_.lora = nn::LoraConfig::disabled();  // enable_lora records it again
  p->config_.language_lora = nn::LoraConfig::disabled();
  {
    // Every initial weight is drawn from `seed` alone, whatever else the process draws.
    const at::Generator gen = make_torch_generator(seed);
    const TorchGeneratorScope scope(gen);
    p->model_ = PolicyModel(p->config_, p->tokenizer_);
    redraw_torch_default_init(*p->model_, gen);  // torch's own Conv2d layers (vision)
  }
  if (config.lora.enabled()) p->enable_lora(config.lora, seed);
  if (config.language_lora.enabled()) p->enable_language_lora(config.language_lora, seed);
  return p;
}

namespace {

// actions [B, H, D] with `sign` × state[:, d] added on every relative dim d
// (PolicyConfig::relative_action_dims): −1 turns absolute actions into the model's, +1 back.
torch::Tensor shift_by_state(const torch::Tensor& actions, const torch::Tensor& state,
                             const std::vector<std::int64_t>& dims, double sign) {
  if (dims.empty()) return actions;
  if (!state.defined()) {
    throw_invalid_argument("relative_action_dims: actions are relative to a state, and none came");
  }
  const torch::Tensor idx = torch::tensor(dims, torch::kLong);
  torch::Tensor shift = torch::zeros({state.size(0), actions.size(2)}, actions.options());
  shift.index_copy_(1, idx, state.index_select(1, idx).to(actions.dtype()));
  return actions + shift.unsqueeze(1) * sign;
}

}  // namespace

EpisodeState Policy::new_episode(std::uint64_t seed, const ThinkingOptions& thinking) const {
  thinking.validate();
  if (thinking.latent_every > 1 && describe_head(config_.head).emits_commands) {
    throw_invalid_argument("latent_every: the " + config_.head +
                           " head decodes its command from the prefix each call; caching it "
                           "needs an action expert (flow, diffusion) or another continuous head");
  }
  if (thinking.enabled) {
    if (!tokenizer_) throw_invalid_argument("thinking needs a policy with a tokenizer");
    if (describe_head(config_.head).emits_commands) {
      throw_invalid_argument("thinking: the " + config_.head +
                             " head's text is its action; think-before-act needs an action "
                             "expert (flow, diffusion) or another continuous head");
    }
  }
  EpisodeState state{at::detail::createCPUGenerator(seed), 0};
  state.thinking = thinking;
  return state;
}

torch::Tensor Policy::audio_batch(const std::vector<Observation>& observations) const {
  const std::int64_t rate = config_.audio_encoder.sample_rate;
  const auto n = static_cast<std::int64_t>(std::lround(config_.audio_window_s * rate));
  torch::Tensor out = torch::zeros({static_cast<std::int64_t>(observations.size()), n});
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const AudioClip& heard = observations[i].audio;
    if (heard.empty()) continue;  // no microphone: silence
    // Resample only when the rates differ; no copy otherwise (act() runs this every step).
    AudioClip converted;
    if (heard.sample_rate_hz != rate) converted = audio::resample(heard, static_cast<int>(rate));
    const AudioClip& clip = heard.sample_rate_hz == rate ? heard : converted;
    // The window ends now: keep the newest samples, zeros before the recording began.
    const auto have = static_cast<std::int64_t>(clip.samples.size());
    const std::int64_t take = std::min(have, n);
    std::copy_n(clip.samples.end() - take, take,
                out.data_ptr<float>() + static_cast<std::int64_t>(i) * n + (n - take));
  }
  return out;
}

PolicyBatch Policy::make_batch(const std::vector<Observation>& observations,
                               const std::vector<torch::Tensor>& actions,
                               const std::vector<std::string>& commands) const {
  const auto b = static_cast<std::int64_t>(observations.size());
  if (b == 0) throw_invalid_argument("make_batch: no observations");
  PolicyBatch batch;
  const std::int64_t s = config_.image_size;
  if (!config_.cameras.empty()) {
    std::vector<torch::Tensor> per_obs;
    for (const auto& obs : observations) {
      std::vector<torch::Tensor> cams;
      for (const auto& cam : config_.cameras) {
        auto it = obs.images.find(cam);
        if (it == obs.images.end())
          throw_invalid_argument("observation has no image from camera '" + cam + "'");
        Image img = it->second;
        if (img.channels != 3)
          throw_invalid_argument("camera '" + cam + "' image must be RGB (3 channels)");
        if (img.width != s || img.height != s)
          img = resize(img, static_cast<int>(s), static_cast<int>(s));
        cams.push_back(image_to_tensor(img));
      }
      per_obs.push_back(torch::stack(cams));
    }
    batch.images = torch::stack(per_obs);
  }
  if (config_.use_audio) batch.audio = audio_batch(observations);
  if (config_.state_dim > 0 || config_.aux_state_dims > 0) {
    const std::int64_t n = config_.state_dim, a = config_.aux_state_dims;
    std::vector<torch::Tensor> states, aux;
    for (const auto& obs : observations) {
      const auto size = static_cast<std::int64_t>(obs.state.size());
      const bool with_aux = a > 0 && size == n + a;  // training data with the targets
      if (n > 0 && size != n && !with_aux) {
        throw_invalid_argument("observation state has " + std::to_string(obs.state.size()) +
                               " values, the policy expects " + std::to_string(n) +
                               (a > 0 ? " (or " + std::to_string(n + a) + " with its " +
                                            std::to_string(a) + " auxiliary targets)"
                                      : std::string()));
      }
      const torch::Tensor t = torch::tensor(obs.state, torch::kDouble).to(torch::kFloat);
      if (n > 0) states.push_back(t.narrow(0, 0, n));
      if (with_aux) aux.push_back(t.narrow(0, n, a));
    }
    if (n > 0) batch.state = torch::stack(states);
    // All or nothing: a batch mixing observations with and without targets has none.
    if (!aux.empty() && aux.size() == observations.size()) batch.aux_targets = torch::stack(aux);
  }
  if (config_.use_instruction) {
    std::vector<std::vector<text::TokenId>> ids;
    std::size_t longest = 1;
    for (const auto& obs : observations) {
      auto t = tokenizer_->encode(obs.instruction, /*parse_special=*/false);
      if (static_cast<std::int64_t>(t.size()) > config_.max_instruction_tokens) {
        t.resize(static_cast<std::size_t>(config_.max_instruction_tokens));
      }
      longest = std::max(longest, t.size());
      ids.push_back(std::move(t));
    }
    batch.text_ids = torch::zeros({b, static_cast<std::int64_t>(longest)}, torch::kLong);
    batch.text_valid = torch::zeros({b, static_cast<std::int64_t>(longest)}, torch::kBool);
    for (std::int64_t i = 0; i < b; ++i) {
      for (std::size_t j = 0; j < ids[i].size(); ++j) {
        batch.text_ids[i][static_cast<std::int64_t>(j)] = ids[i][j];
        batch.text_valid[i][static_cast<std::int64_t>(j)] = true;
      }
    }
  }
  if (!actions.empty()) {
    if (static_cast<std::int64_t>(actions.size()) != b)
      throw_invalid_argument("make_batch: one action chunk per observation");
    batch.actions = torch::stack(actions).to(torch::kFloat);
    if (batch.actions.size(1) != config_.chunk_size ||
        batch.actions.size(2) != config_.action_dim) {
      throw_invalid_argument("action chunks must be [" + std::to_string(config_.chunk_size) + ", " +
                             std::to_string(config_.action_dim) + "], got " +
                             c10::str(actions[0].sizes()));
    }
  }
  if (!commands.empty()) {
    auto* json = dynamic_cast<JsonCommandHead*>(model_->head.get());
    if (json == nullptr)
      throw_invalid_argument("make_batch: commands given but the head is not json");
    batch.command_ids = json->encode_targets(commands);
  }
  return batch;
}

torch::Tensor Policy::encode_audio(const torch::Tensor& audio) const {
  if (!config_.use_audio) throw_invalid_argument("encode_audio: the policy does not hear");
  auto& m = *model_.ptr();  // forward() is not const; the weights stay unchanged
  return m.audio_encoder->forward(audio).frames;
}

bool Policy::audio_encoder_frozen() const {
  if (!config_.use_audio) return false;
  for (const auto& p : model_->audio_encoder->parameters()) {
    if (p.requires_grad()) return false;
  }
  return true;
}

torch::Tensor Policy::camera_tokens(const PolicyBatch& batch) const {
  if (config_.cameras.empty()) throw_invalid_argument("the policy reads no camera");
  auto& m = *model_.ptr();  // the modules run non-const forward()s; the weights stay unchanged
  const std::int64_t b = batch.images.size(0), n_cam = batch.images.size(1);
  torch::Tensor flat = batch.images.flatten(0, 1);  // [B·N, 3, S, S]
  torch::Tensor feats;
  if (auto* vit = dynamic_cast<nn::VitEncoderImpl*>(m.vision.get())) {
    feats = vit->forward(flat);
  } else {
    feats = dynamic_cast<nn::ResNetEncoderImpl*>(m.vision.get())->forward(flat);
  }
  torch::Tensor tokens = m.projector->forward(feats);  // [B·N, P, W]
  tokens = tokens.view({b, n_cam, tokens.size(1), tokens.size(2)}) +
           m.camera_embed.view({1, n_cam, 1, -1});
  return tokens.flatten(1, 2);
}

HeadContext Policy::encode_tokens(const PolicyBatch& batch, bool need_hidden,
                                  torch::Tensor* camera_tokens) const {
  auto& m = *model_.ptr();  // the modules run non-const forward()s; the weights stay unchanged
  std::vector<torch::Tensor> parts, valid;
  std::int64_t b = 0;
  if (!config_.cameras.empty()) {
    b = batch.images.size(0);
    parts.push_back(this->camera_tokens(batch));
    valid.push_back(torch::ones({b, parts.back().size(1)}, torch::kBool));
    if (camera_tokens != nullptr) *camera_tokens = parts.back();
    if (config_.aux_token) {  // the estimated positions, read as they are estimated
      parts.push_back(m.aux_proj->forward(predict_aux(parts.front()).detach()).unsqueeze(1));
      valid.push_back(torch::ones({b, 1}, torch::kBool));
    }
  }
  if (config_.use_audio) {
    if (!batch.audio.defined()) throw_invalid_argument("the policy hears: the batch needs audio");
    b = batch.audio.size(0);
    parts.push_back(m.audio_prefix->forward(
        batch.audio_frames.defined() ? batch.audio_frames : encode_audio(batch.audio)));
    valid.push_back(torch::ones({b, parts.back().size(1)}, torch::kBool));
  }
  if (config_.state_dim > 0) {
    b = batch.state.size(0);
    parts.push_back(m.state_proj->forward(m.state_normalizer->normalize(batch.state)).unsqueeze(1));
    valid.push_back(torch::ones({b, 1}, torch::kBool));
  }
  if (config_.use_instruction) {
    b = batch.text_ids.size(0);
    parts.push_back(m.backbone->embed(batch.text_ids));
    valid.push_back(batch.text_valid);
  }
  const std::int64_t k = config_.latent_queries;
  if (k > 0) {
    parts.push_back(m.latent_queries.unsqueeze(0).expand({b, -1, -1}));
    valid.push_back(torch::ones({b, k}, torch::kBool));
  }
  torch::Tensor x = torch::cat(parts, 1);
  torch::Tensor key_valid = torch::cat(valid, 1);
  const std::int64_t p = x.size(1);
  // Padding takes no position (see HeadContext::suffix_positions).
  torch::Tensor pos = (key_valid.to(torch::kLong).cumsum(1) - 1).clamp_min(0);
  torch::Tensor mask = nn::block_attention_mask(torch::zeros({b, p}, torch::kLong), key_valid);
  HeadContext ctx;
  ctx.prefix = m.backbone->forward_embeds(x, pos, mask, nullptr, &ctx.prefix_kv, need_hidden);
  ctx.prefix_kv.key_valid = key_valid;
  ctx.backbone = m.backbone.get();
  return ctx;
}

HeadContext Policy::encode_prefix(const PolicyBatch& batch, bool need_hidden,
                                  torch::Tensor* camera_tokens) const {
  const std::int64_t k = config_.latent_queries;
  if (k == 0) return encode_tokens(batch, need_hidden, camera_tokens);
  torch::Tensor cameras;
  const bool want = config_.expert_film || camera_tokens != nullptr;
  HeadContext full = encode_tokens(batch, /*need_hidden=*/true, want ? &cameras : nullptr);
  if (camera_tokens != nullptr) *camera_tokens = cameras;
  return latent_action_context(full, config_.expert_film ? cameras : torch::Tensor());
}

torch::Tensor Policy::predict_aux(const torch::Tensor& camera_tokens) const {
  if (config_.aux_state_dims == 0) throw_invalid_argument("the policy has no aux_state_dims");
  auto& m = *model_.ptr();  // forward() is not const; the weights stay unchanged
  const double scale = 1.0 / std::sqrt(static_cast<double>(camera_tokens.size(-1)));
  // Each learned query attends over every camera token: a soft "where" per query.
  const torch::Tensor scores =
      torch::matmul(m.aux_queries.unsqueeze(0), camera_tokens.transpose(1, 2)) * scale;
  const torch::Tensor pooled = torch::matmul(torch::softmax(scores, -1), camera_tokens);
  return m.aux_head->forward(pooled.flatten(1));  // [B, aux_state_dims]
}

torch::Tensor Policy::estimate_aux(const PolicyBatch& batch) const {
  return model_->aux_normalizer->unnormalize(predict_aux(camera_tokens(batch)));
}

torch::Tensor Policy::aux_loss(const torch::Tensor& camera_tokens,
                               const torch::Tensor& targets) const {
  return torch::mse_loss(predict_aux(camera_tokens),
                         model_->aux_normalizer->normalize(targets.to(torch::kFloat)));
}

HeadContext Policy::latent_action_context(const HeadContext& full,
                                          const torch::Tensor& camera_tokens) const {
  const std::int64_t k = config_.latent_queries, b = full.batch();
  auto& m = *model_.ptr();  // the modules run non-const forward()s; the weights stay unchanged
  HeadContext out;
  out.prefix = full.prefix.narrow(1, full.length() - k, k);  // the latent actions C [B, K, W]
  if (camera_tokens.defined()) {
    out.prefix =
        torch::cat({out.prefix, m.expert_film->forward(camera_tokens, out.prefix.mean(1))}, 1);
  }
  out.backbone = full.backbone;
  // Each backbone layer's own norm and k/v projections turn the tokens into that layer's
  // keys/values, so the expert's layer-to-layer reading (action_expert.h) is unchanged: every
  // layer of it now reads the latent actions (and the modulated camera tokens), at positions
  // 0, 1, ….
  const std::int64_t n = out.prefix.size(1);
  const torch::Tensor pos = torch::arange(n, torch::kLong).unsqueeze(0).expand({b, -1});
  for (nn::DecoderLayer layer : m.backbone->model->layer_list) {
    out.prefix_kv.layers.push_back(layer->forward_kv(out.prefix, pos, nullptr));
  }
  out.prefix_kv.key_valid = torch::ones({b, n}, torch::kBool);
  return out;
}

torch::Tensor Policy::loss(const PolicyBatch& batch, c10::optional<at::Generator> generator) const {
  const TorchGeneratorScope scope(std::move(generator));  // head noise, LoRA dropout
  // Every head's loss reads the prefix through its cache only.
  const bool aux = config_.aux_state_dims > 0 && batch.aux_targets.defined();
  torch::Tensor cameras;
  HeadContext ctx = encode_prefix(batch, /*need_hidden=*/false, aux ? &cameras : nullptr);
  if (describe_head(config_.head).emits_commands) {
    if (!batch.command_ids.defined()) {
      throw_invalid_argument(config_.head + " head loss needs command_ids");
    }
    return model_->head->loss(ctx, batch.command_ids);
  }
  if (!batch.actions.defined()) throw_invalid_argument("loss needs actions in the batch");
  const torch::Tensor actions =
      shift_by_state(batch.actions, batch.state, config_.relative_action_dims, -1.0);
  torch::Tensor loss = model_->head->loss(ctx, model_->action_normalizer->normalize(actions));
  if (aux) loss = loss + config_.aux_weight * aux_loss(cameras, batch.aux_targets);
  return loss;
}

std::vector<Observation> Policy::with_typical_state(std::vector<Observation> observations) const {
  if (config_.state_dim == 0) return observations;
  const torch::Tensor mean = model_->state_normalizer->mean.to(torch::kDouble).contiguous();
  const std::vector<double> typical(mean.data_ptr<double>(),
                                    mean.data_ptr<double>() + mean.numel());
  for (Observation& o : observations) {
    if (o.state.empty()) o.state = typical;
  }
  return observations;
}

PolicyBatch Policy::make_text_batch(const std::vector<Observation>& observations,
                                    const std::vector<std::string>& answers) const {
  if (!tokenizer_) throw_invalid_argument("text training needs a policy with a tokenizer");
  if (answers.size() != observations.size())
    throw_invalid_argument("make_text_batch: one answer per observation");
  PolicyBatch batch = make_batch(with_typical_state(observations));
  batch.answer_ids = encode_text_targets(*tokenizer_, answers, newline_token(*tokenizer_));
  return batch;
}

torch::Tensor Policy::text_loss(const PolicyBatch& batch,
                                c10::optional<at::Generator> generator) const {
  if (!batch.answer_ids.defined()) throw_invalid_argument("text_loss needs answer_ids");
  const TorchGeneratorScope scope(std::move(generator));  // LoRA dropout
  return teacher_forced_loss(encode_tokens(batch), model_->answer_begin, batch.answer_ids);
}

std::string Policy::answer(const Observation& observation, std::int64_t max_tokens) const {
  if (!tokenizer_) throw_invalid_argument("answering needs a policy with a tokenizer");
  torch::NoGradGuard no_grad;
  HeadContext ctx = encode_tokens(make_batch(with_typical_state({observation})));
  return greedy_text(ctx, model_->answer_begin, *tokenizer_, newline_token(*tokenizer_),
                     max_tokens);
}

std::vector<std::string> Policy::enable_lora(const nn::LoraConfig& lora, std::uint64_t seed) {
  if (config_.lora.enabled()) throw_invalid_argument("policy already has LoRA adapters");
  auto adapted = nn::apply_lora(*model_, lora, seed);
  config_.lora = lora;
  return adapted;
}

std::vector<std::string> Policy::enable_language_lora(const nn::LoraConfig& lora,
                                                      std::uint64_t seed) {
  if (config_.language_lora.enabled()) {
    throw_invalid_argument("policy already has language adapters");
  }
  if (!config_.lora.enabled()) {
    throw_bad_config("language_lora goes beside an action adapter: the policy has no lora");
  }
  auto adapted = nn::add_language_lora(*model_, lora, mix_seed(seed, 0x6C616E67ULL));  // "lang"
  config_.language_lora = lora;
  return adapted;
}

void Policy::fit_normalizers(const torch::Tensor& actions, const torch::Tensor& all_states) {
  const std::int64_t n = config_.state_dim, a = config_.aux_state_dims;
  torch::Tensor states = all_states;
  if (all_states.defined() && a > 0 && all_states.size(-1) == n + a) {
    model_->aux_normalizer->fit(all_states.narrow(-1, n, a));
    states = n > 0 ? all_states.narrow(-1, 0, n) : torch::Tensor();
  }
  model_->action_normalizer->fit(
      shift_by_state(actions, states, config_.relative_action_dims, -1.0));
  if (states.defined() && model_->state_normalizer) model_->state_normalizer->fit(states);
}

PolicyOutput Policy::act(const Observation& obs, EpisodeState& state) const {
  const bool was_training = model_->is_training();
  if (was_training)
    throw_invalid_argument("Policy::act needs the model in eval mode (call model()->eval())");
  PolicyOutput out;
  torch::Tensor actions;
  // Think first (thinking.h): answer the instruction, at every `every`-th call, and act on the
  // instruction with the response appended.
  const Observation* acting = &obs;
  Observation thought_obs;
  if (state.thinking.enabled) {
    if (state.thought_call < 0 || state.calls - state.thought_call >= state.thinking.every) {
      state.thought = answer(obs, state.thinking.max_tokens);
      state.thought_call = state.calls;
      out.thought_fresh = true;
      state.latent.reset();  // a new answer is a new prefix
    }
    out.thought = state.thought;
    thought_obs = obs;
    thought_obs.instruction = with_thought(obs.instruction, state.thought);
    acting = &thought_obs;
  }
  {
    // InferenceMode, not just NoGradGuard: no version counters or autograd metadata on the
    // intermediate tensors. Its tensors may not be modified outside such a scope, so the one
    // result leaves as an ordinary tensor (cloned below).
    c10::InferenceMode inference;
    PolicyBatch batch = make_batch({*acting});
    // Latent-action caching (ThinkingOptions::latent_every): reuse the prefix encoded earlier.
    const std::int64_t every = state.thinking.latent_every;
    std::shared_ptr<const HeadContext> held = state.latent;
    if (!held || state.calls - state.latent_call >= every) {
      held = std::make_shared<const HeadContext>(encode_prefix(batch));
      if (every > 1) {  // kept for the next every − 1 calls
        state.latent = held;
        state.latent_call = state.calls;
      }
    }
    const HeadContext& ctx = *held;
    if (auto* json = dynamic_cast<JsonCommandHead*>(model_->head.get())) {
      auto [cmd, text] = json->decide(ctx, state.generator);
      auto [d, a] = cmd.signature();
      out.command = cmd;
      out.command_text = text;
      actions = torch::tensor({static_cast<float>(d), static_cast<float>(a)}).view({1, 2});
    } else {
      torch::Tensor a = model_->head->sample(ctx, 1, state.generator);  // [1, H, D] normalized
      actions = shift_by_state(model_->action_normalizer->unnormalize(a), batch.state,
                               config_.relative_action_dims, 1.0)[0];
    }
    // No caller (robot, server, evaluation) may receive a NaN or Inf as an action.
    if (!torch::isfinite(actions).all().item<bool>()) {
      const torch::Tensor first = (~torch::isfinite(actions)).nonzero()[0];
      const std::int64_t step = first[0].item<std::int64_t>(), dim = first[1].item<std::int64_t>();
      const double x = actions[step][dim].item<double>();
      throw Error(ErrorCategory::kInternal,
                  "policy: the action chunk holds a non-finite value (step " +
                      std::to_string(step) + ", dim " + std::to_string(dim) + " is " +
                      (std::isnan(x) ? "NaN"
                       : x > 0       ? "Inf"
                                     : "-Inf") +
                      "); this checkpoint's weights or normalization statistics do not give "
                      "finite actions");
    }
  }
  out.chunk.actions = actions.clone(at::MemoryFormat::Contiguous);
  out.chunk.start_s = obs.time_s;
  out.chunk.dt_s = config_.control_dt_s;
  ++state.calls;
  return out;
}

std::vector<std::pair<std::string, torch::Tensor>> Policy::state_tensors() const {
  std::vector<std::pair<std::string, torch::Tensor>> out;
  for (const auto& p : model_->named_parameters(true)) out.emplace_back(p.key(), p.value());
  for (const auto& b : model_->named_buffers(true)) out.emplace_back(b.key(), b.value());
  return out;
}

void Policy::save(const std::filesystem::path& dir) const {
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "config.json", config::to_json(config_).dump(2) + "\n");
  if (!tokenizer_json_.empty()) write_file_atomic(dir / "tokenizer.json", tokenizer_json_);
  auto tensor_json = [](const torch::Tensor& t) {
    torch::Tensor c = t.to(torch::kDouble).contiguous();
    return std::vector<double>(c.data_ptr<double>(), c.data_ptr<double>() + c.numel());
  };
  nlohmann::json norm;
  for (const auto& [name, n] : {std::pair{std::string("action"), model_->action_normalizer},
                                std::pair{std::string("state"), model_->state_normalizer}}) {
    if (!n) continue;
    norm[name] = {{"mode", to_string(n->mode())}, {"mean", tensor_json(n->mean)},
                  {"std", tensor_json(n->std)},   {"min", tensor_json(n->min)},
                  {"max", tensor_json(n->max)},   {"q01", tensor_json(n->q01)},
                  {"q99", tensor_json(n->q99)}};
  }
  write_file_atomic(dir / "normalization.json", norm.dump(2) + "\n");
  // Weights last: a directory with model.safetensors is complete.
  safetensors::NamedTensors tensors;
  for (auto& [name, t] : state_tensors()) tensors.emplace_back(name, t.detach());
  safetensors::save(
      dir / "model.safetensors", tensors,
      {{"format", "libvla-policy"}, {"format_version", std::to_string(kPolicyFormatVersion)}});
}

std::shared_ptr<const Policy> Policy::load(const std::filesystem::path& dir) {
  return load_for_training(dir);
}

std::shared_ptr<Policy> Policy::load_for_training(const std::filesystem::path& dir) {
  const std::string config_path = (dir / "config.json").string();
  nlohmann::json config_json;
  try {
    config_json = nlohmann::json::parse(read_file(dir / "config.json"));
  } catch (const nlohmann::json::exception& e) {
    throw_bad_file(config_path + ": " + e.what());
  }
  std::string tok;
  if (std::filesystem::exists(dir / "tokenizer.json")) tok = read_file(dir / "tokenizer.json");
  std::shared_ptr<Policy> policy;
  try {
    policy = create(config::from_json<PolicyConfig>(config_json, config_path), tok);
  } catch (const Error& e) {
    // validate()'s limits and rules name the key; say which file broke them.
    const std::string what = e.what();
    if (e.category() != ErrorCategory::kBadConfig || what.find(config_path) != std::string::npos)
      throw;
    throw_bad_config(config_path + ": " + what);
  }
  auto loaded = safetensors::load(dir / "model.safetensors");
  const std::string file = (dir / "model.safetensors").string();
  std::set<std::string> expected;
  std::string problems, non_finite;
  torch::NoGradGuard no_grad;
  for (auto& [name, t] : policy->state_tensors()) {
    expected.insert(name);
    auto it = loaded.find(name);
    if (it == loaded.end()) {
      problems += "\n  missing tensor '" + name + "'";
      continue;
    }
    if (it->second.sizes() != t.sizes() || it->second.scalar_type() != t.scalar_type()) {
      problems += "\n  tensor '" + name + "' is " + c10::str(it->second.sizes()) + " " +
                  std::string(c10::toString(it->second.scalar_type())) + ", the model expects " +
                  c10::str(t.sizes()) + " " + std::string(c10::toString(t.scalar_type()));
      continue;
    }
    if (it->second.is_floating_point()) {
      const std::int64_t bad = (~torch::isfinite(it->second)).sum().item<std::int64_t>();
      if (bad > 0) {
        non_finite += "\n  tensor '" + name + "': " + std::to_string(bad) + " of " +
                      std::to_string(it->second.numel()) + " values are NaN or Inf";
      }
    }
    t.copy_(it->second);
  }
  for (const auto& [name, t] : loaded) {
    if (expected.count(name) == 0) problems += "\n  unexpected tensor '" + name + "'";
  }
  if (!problems.empty()) throw_bad_file(file + " does not match config.json:" + problems);
  // A diverged or corrupted run: its actions would be NaN, so it is refused here, by name.
  if (!non_finite.empty()) throw_bad_file(file + " holds non-finite weights:" + non_finite);
  std::vector<std::pair<std::string, const NormalizerImpl*>> normalizers = {
      {"action", policy->model_->action_normalizer.get()}};
  if (policy->model_->state_normalizer)
    normalizers.emplace_back("state", policy->model_->state_normalizer.get());
  check_normalization_file(dir / "normalization.json", normalizers);
  policy->model_->eval();
  return policy;
}

}  // namespace vla::policy
