#include "vla/train/audio_alignment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/log.h"
#include "vla/core/plot.h"
#include "vla/core/progress.h"
#include "vla/core/rng.h"
#include "vla/core/safetensors_torch.h"
#include "vla/data/episode_summary.h"
#include "vla/text/bpe_trainer.h"
#include "vla/text/hf_tokenizer.h"
#include "vla/train/audio_alignment_report.h"
#include "vla/train/audio_pretraining.h"
#include "vla/train/audio_retrieval.h"
#include "vla/train/audio_text_model.h"
#include "vla/train/lr_schedule.h"

namespace vla::train {
namespace {

using audio::SoundKind;
using Ids = std::vector<text::TokenId>;

// The text the LM learns before it hears anything: captions of random label sets in every
// template (the classes' phrases and the caption grammar; which sound is which comes later).
std::vector<std::string> caption_corpus(const audio::SoundCorpus& corpus, std::int64_t count,
                                        Rng& rng) {
  std::vector<SoundKind> sounding;
  for (SoundKind k : corpus.classes()) {
    if (k != SoundKind::kSilence) sounding.push_back(k);
  }
  std::vector<std::string> texts;
  for (std::int64_t i = 0; i < count; ++i) {
    std::vector<SoundKind> labels;
    if (rng.bernoulli(0.04)) {
      labels = {SoundKind::kSilence};
    } else {
      const auto n = rng.uniform_int(1, std::max(1, corpus.options().max_sounds));
      std::vector<SoundKind> pool = sounding;
      for (std::int64_t j = 0; j < n && !pool.empty(); ++j) {
        const auto pick = static_cast<std::size_t>(
            rng.uniform_int(0, static_cast<std::int64_t>(pool.size()) - 1));
        labels.push_back(pool[pick]);
        pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(pick));
      }
      std::sort(labels.begin(), labels.end());
    }
    texts.push_back(audio::corpus_caption(
        labels, static_cast<int>(rng.uniform_int(0, audio::corpus_caption_templates() - 1))));
  }
  return texts;
}

// The template whose captions start with `anchor`: the generation target is what follows it.
int anchor_template(const std::string& anchor) {
  for (int t = 0; t < audio::corpus_caption_templates(); ++t) {
    if (audio::corpus_caption({SoundKind::kBell}, t).rfind(anchor, 0) == 0) return t;
  }
  throw_bad_config("anchor '" + anchor + "' begins no caption template (e.g. '" +
                   audio::corpus_caption({SoundKind::kBell}, 0) + "')");
}

std::string caption_tail(const std::vector<SoundKind>& labels, int template_index,
                         const std::string& anchor) {
  return audio::corpus_caption(labels, template_index).substr(anchor.size());
}

torch::Tensor encode_rows(const text::Tokenizer& tok, const std::vector<std::string>& texts,
                          text::TokenId end) {
  std::vector<Ids> rows;
  for (const std::string& t : texts) {
    Ids ids = tok.encode(t, false);
    ids.push_back(end);
    rows.push_back(std::move(ids));
  }
  return pad_token_rows(rows);
}

torch::Tensor frames_of(AudioTextModel& model, const torch::Tensor& waves) {
  return in_batches(waves, 128, [&](const torch::Tensor& w) { return model->encode_frames(w); });
}

void set_lr(torch::optim::AdamW& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) {
    static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
  }
}

torch::Tensor info_nce(AudioTextModel& model, const torch::Tensor& a, const torch::Tensor& t) {
  namespace F = torch::nn::functional;
  const auto norm = F::NormalizeFuncOptions().dim(1);
  const torch::Tensor logits = torch::matmul(F::normalize(a, norm), F::normalize(t, norm).t()) *
                               model->logit_scale.clamp_max(std::log(100.0)).exp();
  const torch::Tensor labels = torch::arange(a.size(0), torch::kInt64);
  return 0.5 * (F::cross_entropy(logits, labels) + F::cross_entropy(logits.t(), labels));
}

double pretrain_text_lm(AudioTextModel& model, const text::Tokenizer& tok,
                        const std::vector<std::string>& texts, text::TokenId end,
                        const AudioAlignConfig& config) {
  const torch::Tensor rows = encode_rows(tok, texts, end);
  std::vector<torch::Tensor> params;
  for (auto& p : model->lm->parameters()) params.push_back(p);
  torch::optim::AdamW optimizer(params,
                                torch::optim::AdamWOptions(config.lm_lr).weight_decay(0.01));
  ScheduleConfig schedule;
  schedule.warmup_steps = std::min<std::int64_t>(100, config.lm_steps / 10);
  schedule.min_lr_ratio = 0.05;
  ProgressBar bar("text LM", config.lm_steps);
  double smoothed = 0;
  for (std::int64_t step = 0; step < config.lm_steps; ++step) {
    set_lr(optimizer, learning_rate(schedule, config.lm_lr, step, config.lm_steps));
    const torch::Tensor idx = torch::randint(rows.size(0), {config.batch_size}, torch::kInt64);
    const torch::Tensor loss = model->text_lm_loss(rows.index({idx}));
    optimizer.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(params, 1.0);
    optimizer.step();
    smoothed = step == 0 ? loss.item<double>() : 0.95 * smoothed + 0.05 * loss.item<double>();
    bar.set_field("loss", smoothed);
    bar.advance();
  }
  bar.finish();
  return smoothed;
}

struct AlignData {
  torch::Tensor frames;       // [N, T', E]
  torch::Tensor caption_ids;  // [N, T] -1 padded: the clip's own caption (contrastive)
  torch::Tensor target_ids;   // [N, T] the anchor template's tail + end (generation)
};

AlignData align_data(AudioTextModel& model, const ClipPool& pool, const text::Tokenizer& tok,
                     text::TokenId end, int anchor_t, const std::string& anchor) {
  std::vector<std::string> tails;
  for (const auto& labels : pool.label_sets)
    tails.push_back(caption_tail(labels, anchor_t, anchor));
  return {frames_of(model, pool.waves), encode_rows(tok, pool.captions, end),
          encode_rows(tok, tails, end)};
}

}  // namespace

AudioAlignConfig::AudioAlignConfig() {
  lm.hidden_size = 128;
  lm.intermediate_size = 344;
  lm.num_layers = 2;
  lm.num_heads = 4;
  lm.num_kv_heads = 2;
  lora.rank = 8;
  lora.alpha = 16;
  lora.target_modules = {"q_proj", "v_proj"};
}

void AudioAlignConfig::validate() const {
  lm.validate();
  prefix.validate();
  if (lora.enabled()) lora.validate();
  auto positive = [](std::int64_t v, const char* key) {
    if (v < 1) throw_bad_config(std::string(key) + " must be >= 1, got " + std::to_string(v));
  };
  positive(text_captions, "text_captions");
  positive(train_clips, "train_clips");
  positive(steps, "steps");
  positive(batch_size, "batch_size");
  positive(threads, "threads");
  positive(log_every, "log_every");
  if (lm_steps < 0) throw_bad_config("lm_steps must be >= 0");
  if (eval_clips < 64) throw_bad_config("eval_clips must be >= 64 (Recall@k is in batches of 64)");
  if (vocab_size < 300) throw_bad_config("vocab_size must be >= 300 (256 bytes + merges)");
  if (!(lr > 0) || !(lm_lr > 0)) throw_bad_config("lr and lm_lr must be > 0");
  if (contrastive_weight < 0 || generation_weight < 0 ||
      contrastive_weight + generation_weight <= 0) {
    throw_bad_config("contrastive_weight and generation_weight must be >= 0, not both 0");
  }
  if (encoder.empty()) throw_bad_config("encoder must name a `vla audio pretrain` directory");
  anchor_template(anchor);
}

namespace {

nlohmann::json split_json(const AlignmentSplitScores& s) {
  return {{"recall_at_1", s.recall_at_1},
          {"recall_at_5", s.recall_at_5},
          {"queries", s.queries},
          {"positive_cosine_mean", s.positive_cosine_mean},
          {"negative_cosine_mean", s.negative_cosine_mean},
          {"caption_label_recall", s.caption_label_recall},
          {"caption_label_precision", s.caption_label_precision}};
}

// Projector, <audio> tokens, LoRA and the temperature train; the encoder and the LM's own
// weights are frozen (LoRA off: the LM stays frozen as a whole).
std::vector<torch::Tensor> trainable_for_alignment(AudioTextModel& model,
                                                   const AudioAlignConfig& c) {
  if (c.lora.enabled()) {
    nn::apply_lora(*model->lm, c.lora, static_cast<std::uint64_t>(c.seed));
  } else {
    for (auto& p : model->lm->parameters()) p.set_requires_grad(false);
  }
  std::vector<torch::Tensor> params;
  for (auto& p : model->parameters()) {
    if (p.requires_grad()) params.push_back(p);
  }
  return params;
}

double run_alignment(AudioTextModel& model, const AlignData& data,
                     const std::vector<text::TokenId>& anchor, const AudioAlignConfig& c,
                     std::vector<torch::Tensor>& params, plot::LineChart& curves) {
  torch::optim::AdamW optimizer(params,
                                torch::optim::AdamWOptions(c.lr).weight_decay(c.weight_decay));
  ScheduleConfig schedule;
  schedule.warmup_steps = c.warmup_steps;
  schedule.min_lr_ratio = 0.05;
  curves.series = {{"InfoNCE", {}, {}}, {"caption CE", {}, {}}};
  ProgressBar bar("align", c.steps);
  double con_s = 0, gen_s = 0;
  model->train();
  model->encoder->eval();
  for (std::int64_t step = 0; step < c.steps; ++step) {
    set_lr(optimizer, learning_rate(schedule, c.lr, step, c.steps));
    const torch::Tensor idx =
        torch::randperm(data.frames.size(0), torch::kInt64).slice(0, 0, c.batch_size);
    const torch::Tensor frames = data.frames.index({idx});
    torch::Tensor loss = torch::zeros({});
    double con = 0, gen = 0;
    if (c.contrastive_weight > 0) {
      const torch::Tensor l = info_nce(model, model->audio_embedding(frames),
                                       model->text_embedding(data.caption_ids.index({idx})));
      loss = loss + c.contrastive_weight * l;
      con = l.item<double>();
    }
    if (c.generation_weight > 0) {
      const torch::Tensor l = model->caption_loss(frames, anchor, data.target_ids.index({idx}));
      loss = loss + c.generation_weight * l;
      gen = l.item<double>();
    }
    optimizer.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(params, 1.0);
    optimizer.step();
    con_s = step == 0 ? con : 0.95 * con_s + 0.05 * con;
    gen_s = step == 0 ? gen : 0.95 * gen_s + 0.05 * gen;
    if (step % c.log_every == 0 || step + 1 == c.steps) {
      curves.series[0].x.push_back(static_cast<double>(step));
      curves.series[0].y.push_back(con_s);
      curves.series[1].x.push_back(static_cast<double>(step));
      curves.series[1].y.push_back(gen_s);
    }
    bar.set_field("nce", con_s);
    bar.set_field("ce", gen_s);
    bar.advance();
  }
  bar.finish();
  return c.contrastive_weight * con_s + c.generation_weight * gen_s;
}

void save_alignment(AudioTextModel& model, const AudioAlignConfig& c,
                    const std::string& tokenizer_json, const std::filesystem::path& out) {
  write_file_atomic(out / "tokenizer.json", tokenizer_json);
  // Policy names, LoRA merged into the LM's weights (the policy's backbone has no adapters);
  // the model is not used after this.
  if (c.lora.enabled()) nn::merge_lora(*model->lm);
  safetensors::NamedTensors tensors;
  auto add = [&](torch::nn::Module& m, const std::string& prefix) {
    for (const auto& p : m.named_parameters(true)) {
      const std::string& name = p.key();
      if (name.find("lora_") != std::string::npos) continue;  // merged above
      tensors.emplace_back(prefix + name, p.value().detach());
    }
    for (const auto& b : m.named_buffers(true)) tensors.emplace_back(prefix + b.key(), b.value());
  };
  add(*model->encoder, "audio_encoder.");
  add(*model->prefix, "audio_prefix.");
  add(*model->lm, "backbone.");
  safetensors::save(out / "model.safetensors", tensors, {{"format", "libvla-audio-align"}});
  nlohmann::json cfg = config::to_json(c);
  cfg["logit_scale"] = model->logit_scale.item<double>();
  cfg["audio_encoder"] = config::to_json(model->encoder->config());
  write_file_atomic(out / "config.json", cfg.dump(2) + "\n");
}

// The instructions of the named episode datasets (attributes only: no frames are read).
std::vector<std::string> dataset_instructions(const std::vector<std::string>& dirs) {
  std::vector<std::string> out;
  for (const std::string& dir : dirs) {
    for (const data::EpisodeSummary& e : data::read_episode_summaries(dir)) {
      if (!e.error.empty()) throw Error(ErrorCategory::kBadFile, e.error);
      if (!e.instruction.empty()) out.push_back(e.instruction);
    }
  }
  return out;
}

}  // namespace

AudioAlignResult align_audio(const AudioAlignConfig& c, const std::filesystem::path& out) {
  c.validate();
  torch::set_num_threads(static_cast<int>(c.threads));
  Rng rng = seed_everything(static_cast<std::uint64_t>(c.seed));
  PretrainedAudioEncoder encoder = load_audio_encoder(c.encoder);
  const audio::SoundCorpus corpus(c.corpus.options());
  std::filesystem::create_directories(out);

  // 1. Text LM on captions.
  text::BpeTrainerConfig bpe;
  bpe.vocab_size = static_cast<std::size_t>(c.vocab_size);
  std::vector<std::string> texts = caption_corpus(corpus, c.text_captions, rng);
  const std::vector<std::string> instructions = dataset_instructions(c.instruction_datasets);
  // Instructions are few next to the captions: repeat them to a fifth of the text corpus.
  for (std::size_t i = 0; !instructions.empty() && i < texts.size() / 4; ++i) {
    texts.push_back(instructions[i % instructions.size()]);
  }
  const std::string tokenizer_json = text::train_bpe_tokenizer_json(texts, bpe);
  const auto tok = text::HfTokenizer::from_json(tokenizer_json, "trained tokenizer");
  const text::TokenId end = tok->encode("\n", false).at(0);
  nn::LlamaConfig lm_config = c.lm;
  // As a policy sizes its backbone: the configured vocabulary, grown to the tokenizer's.
  lm_config.vocab_size = std::max(c.lm.vocab_size, static_cast<std::int64_t>(tok->vocab_size()));
  AudioTextModel model(encoder.encoder, c.prefix, lm_config);
  AudioAlignResult result;
  result.text_lm_loss = pretrain_text_lm(model, *tok, texts, end, c);
  // The <audio> tokens start as the word "audio" means to the LM (the seed's choice).
  {
    const std::vector<text::TokenId> word = tok->encode(" audio", false);
    const std::vector<std::int64_t> ids(word.begin(), word.end());
    model->prefix->init_special_tokens(
        model->lm->embed(torch::tensor(ids, torch::kInt64)).mean(0).detach());
  }

  // 2. Alignment.
  const int threads = static_cast<int>(c.threads);
  const int anchor_t = anchor_template(c.anchor);
  const std::vector<text::TokenId> anchor = tok->encode(c.anchor, false);
  const ClipPool train_pool = render_clip_pool(corpus, audio::CorpusSplit::kTrain, 0, c.train_clips,
                                               threads, "train clips");
  const AlignData train = align_data(model, train_pool, *tok, end, anchor_t, c.anchor);
  std::vector<torch::Tensor> params = trainable_for_alignment(model, c);
  for (const auto& p : params) result.trainable_parameters += p.numel();
  log::info("alignment: {} trainable parameters (projector, audio tokens, LoRA, temperature)",
            result.trainable_parameters);
  plot::LineChart curves{"stage 1 alignment", "step", "loss (smoothed)", {}};
  const auto start = std::chrono::steady_clock::now();
  result.final_loss = run_alignment(model, train, anchor, c, params, curves);
  result.steps_per_s =
      static_cast<double>(c.steps) /
      std::max(1e-9,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  write_png(out / "loss.png", plot::render_line_chart(curves));

  // 3. Held-out figures.
  nlohmann::json metrics = {{"text_lm_loss", result.text_lm_loss},
                            {"final_loss", result.final_loss},
                            {"steps_per_s", result.steps_per_s},
                            {"trainable_parameters", result.trainable_parameters},
                            {"logit_scale", model->logit_scale.item<double>()}};
  for (audio::CorpusSplit split :
       {audio::CorpusSplit::kHeldOutClips, audio::CorpusSplit::kHeldOutCombinations}) {
    const std::string name = audio::to_string(split);
    const ClipPool pool = render_clip_pool(corpus, split, 0, c.eval_clips, threads, name);
    const AlignData data = align_data(model, pool, *tok, end, anchor_t, c.anchor);
    const AlignmentSplitScores s = evaluate_alignment(
        model, {&pool, data.frames, data.caption_ids, name}, *tok, anchor, end, c.anchor, 200, out);
    (split == audio::CorpusSplit::kHeldOutClips ? result.held_out_clips
                                                : result.held_out_combinations) = s;
    metrics[name] = split_json(s);
  }
  write_file_atomic(out / "metrics.json", metrics.dump(2) + "\n");
  save_alignment(model, c, tokenizer_json, out);  // last: it merges the LoRA weights
  return result;
}

}  // namespace vla::train
