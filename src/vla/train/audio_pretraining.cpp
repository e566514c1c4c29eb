#include "vla/train/audio_pretraining.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/log.h"
#include "vla/core/plot.h"
#include "vla/core/progress.h"
#include "vla/core/rng.h"
#include "vla/core/safetensors_torch.h"
#include "vla/train/lr_schedule.h"

namespace vla::train {
namespace {

// Average precision of one class: mean precision at each positive, by descending score.
double average_precision(const torch::Tensor& scores, const torch::Tensor& truth) {
  const torch::Tensor order = scores.argsort(0, /*descending=*/true);
  const torch::Tensor t = truth.index({order});
  const double positives = t.sum().item<double>();
  if (positives == 0) return std::nan("");
  const torch::Tensor hits = t.cumsum(0);
  const torch::Tensor ranks = torch::arange(1, t.size(0) + 1, torch::kFloat32);
  return ((hits / ranks) * t).sum().item<double>() / positives;
}

torch::Tensor jitter_gain(const torch::Tensor& waves, double jitter_db, Rng& rng) {
  if (jitter_db <= 0) return waves;
  std::vector<float> gains(static_cast<std::size_t>(waves.size(0)));
  for (float& g : gains)
    g = static_cast<float>(std::pow(10.0, rng.uniform(-jitter_db, jitter_db) / 20));
  return (waves * torch::tensor(gains).unsqueeze(1)).clamp(-1.0, 1.0);
}

nlohmann::json scores_json(const ClassifierScores& s) {
  return {{"mean_average_precision", s.mean_average_precision},
          {"exact_match", s.exact_match},
          {"single_top1", s.single_top1},
          {"clips", s.clips},
          {"single_clips", s.single_clips}};
}

std::vector<std::string> class_names(const audio::SoundCorpus& corpus) {
  std::vector<std::string> names;
  for (audio::SoundKind k : corpus.classes()) names.push_back(audio::to_string(k));
  return names;
}

}  // namespace

void AudioPretrainConfig::validate() const {
  encoder.validate();
  auto positive = [](std::int64_t v, const char* key) {
    if (v < 1) throw_bad_config(std::string(key) + " must be >= 1, got " + std::to_string(v));
  };
  positive(train_clips, "train_clips");
  positive(eval_clips, "eval_clips");
  positive(steps, "steps");
  positive(batch_size, "batch_size");
  positive(threads, "threads");
  positive(log_every, "log_every");
  if (!(lr > 0)) throw_bad_config("lr must be > 0");
  if (batch_size > train_clips) throw_bad_config("batch_size must not exceed train_clips");
}

ClassifierScores score_classifier(nn::AudioClassifier& model, const ClipPool& pool,
                                  std::int64_t batch_size) {
  torch::NoGradGuard no_grad;
  const bool was_training = model->is_training();
  model->eval();
  std::vector<torch::Tensor> chunks;
  for (std::int64_t i = 0; i < pool.waves.size(0); i += batch_size) {
    const auto rows = torch::indexing::Slice(i, std::min(i + batch_size, pool.waves.size(0)));
    chunks.push_back(model->forward(pool.waves.index({rows})));
  }
  model->train(was_training);
  const torch::Tensor logits = torch::cat(chunks, 0);
  const torch::Tensor& truth = pool.labels;
  ClassifierScores s;
  s.clips = logits.size(0);
  double ap_sum = 0;
  int ap_count = 0;
  for (std::int64_t c = 0; c < logits.size(1); ++c) {
    const double ap = average_precision(logits.select(1, c), truth.select(1, c));
    if (std::isnan(ap)) continue;
    ap_sum += ap;
    ++ap_count;
  }
  s.mean_average_precision = ap_count ? ap_sum / ap_count : 0.0;
  const torch::Tensor predicted = (logits > 0).to(torch::kFloat32);
  s.exact_match = (predicted == truth).all(1).to(torch::kFloat32).mean().item<double>();
  const torch::Tensor single = truth.sum(1) == 1;
  s.single_clips = single.sum().item<std::int64_t>();
  if (s.single_clips > 0) {
    const torch::Tensor top = logits.index({single}).argmax(1);
    const torch::Tensor want = truth.index({single}).argmax(1);
    s.single_top1 = (top == want).to(torch::kFloat32).mean().item<double>();
  }
  return s;
}

AudioPretrainResult pretrain_audio_encoder(const AudioPretrainConfig& config,
                                           const std::filesystem::path& out) {
  config.validate();
  torch::set_num_threads(static_cast<int>(config.threads));
  Rng rng = seed_everything(static_cast<std::uint64_t>(config.seed));
  const audio::SoundCorpus corpus(config.corpus.options());
  const int threads = static_cast<int>(config.threads);
  const ClipPool train = render_clip_pool(corpus, audio::CorpusSplit::kTrain, 0, config.train_clips,
                                          threads, "train clips");
  const ClipPool clips = render_clip_pool(corpus, audio::CorpusSplit::kHeldOutClips, 0,
                                          config.eval_clips, threads, "held-out clips");
  const ClipPool combos = render_clip_pool(corpus, audio::CorpusSplit::kHeldOutCombinations, 0,
                                           config.eval_clips, threads, "held-out combinations");

  nn::AudioClassifier model(config.encoder, static_cast<std::int64_t>(corpus.classes().size()));
  AudioPretrainResult result;
  for (const auto& p : model->parameters()) result.parameters += p.numel();
  log::info("audio encoder: {} parameters, {} classes, {} train clips", result.parameters,
            corpus.classes().size(), config.train_clips);
  torch::optim::AdamW optimizer(
      model->parameters(), torch::optim::AdamWOptions(config.lr).weight_decay(config.weight_decay));
  ScheduleConfig schedule;
  schedule.warmup_steps = config.warmup_steps;
  schedule.min_lr_ratio = 0.05;

  plot::Series loss_curve{"train loss (BCE)", {}, {}};
  ProgressBar bar("pretrain", config.steps);
  const auto start = std::chrono::steady_clock::now();
  double smoothed = 0;
  for (std::int64_t step = 0; step < config.steps; ++step) {
    const double lr = learning_rate(schedule, config.lr, step, config.steps);
    for (auto& group : optimizer.param_groups()) {
      static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
    }
    const torch::Tensor idx = torch::randint(train.waves.size(0), {config.batch_size},
                                             torch::TensorOptions().dtype(torch::kInt64));
    const torch::Tensor waves = jitter_gain(train.waves.index({idx}), config.gain_jitter_db, rng);
    const torch::Tensor loss =
        torch::binary_cross_entropy_with_logits(model->forward(waves), train.labels.index({idx}));
    optimizer.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(model->parameters(), 1.0);
    optimizer.step();
    const double l = loss.item<double>();
    smoothed = step == 0 ? l : 0.95 * smoothed + 0.05 * l;
    if (step % config.log_every == 0 || step + 1 == config.steps) {
      loss_curve.x.push_back(static_cast<double>(step));
      loss_curve.y.push_back(smoothed);
    }
    bar.set_field("loss", smoothed);
    bar.advance();
  }
  bar.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.final_loss = smoothed;
  result.steps_per_s = static_cast<double>(config.steps) / std::max(seconds, 1e-9);
  result.held_out_clips = score_classifier(model, clips);
  result.held_out_combinations = score_classifier(model, combos);

  std::filesystem::create_directories(out);
  safetensors::NamedTensors weights;
  for (const auto& p : model->named_parameters(true)) weights.emplace_back(p.key(), p.value());
  for (const auto& b : model->named_buffers(true)) weights.emplace_back(b.key(), b.value());
  safetensors::save(out / "classifier.safetensors", weights);
  const nlohmann::json cfg = {{"encoder", config::to_json(config.encoder)},
                              {"corpus", config::to_json(config.corpus)},
                              {"classes", class_names(corpus)}};
  write_file_atomic(out / "config.json", cfg.dump(2) + "\n");
  const nlohmann::json metrics = {
      {"parameters", result.parameters},
      {"final_loss", result.final_loss},
      {"steps", config.steps},
      {"steps_per_s", result.steps_per_s},
      {"held_out_clips", scores_json(result.held_out_clips)},
      {"held_out_combinations", scores_json(result.held_out_combinations)}};
  write_file_atomic(out / "metrics.json", metrics.dump(2) + "\n");
  plot::LineChart chart{"audio encoder pretraining", "step", "BCE (smoothed)", {loss_curve}};
  write_png((out / "loss.png").string(), plot::render_line_chart(chart));
  return result;
}

PretrainedAudioEncoder load_audio_encoder(const std::filesystem::path& dir) {
  const std::filesystem::path config_path = dir / "config.json";
  nlohmann::json cfg;
  try {
    cfg = nlohmann::json::parse(read_file(config_path));
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCategory::kBadFile, config_path.string() + ": not JSON (" + e.what() + ")");
  }
  if (!cfg.contains("encoder") || !cfg.contains("classes") || !cfg["classes"].is_array()) {
    throw Error(ErrorCategory::kBadFile, config_path.string() +
                                             ": needs \"encoder\" and \"classes\" (written by "
                                             "`vla audio pretrain`)");
  }
  PretrainedAudioEncoder p;
  p.config = config::from_json<nn::AudioEncoderConfig>(cfg["encoder"], config_path.string());
  if (cfg.contains("corpus")) {
    p.corpus = config::from_json<AudioCorpusConfig>(cfg["corpus"], config_path.string());
  }
  for (const auto& c : cfg["classes"]) p.classes.push_back(c.get<std::string>());
  nn::AudioClassifier model(p.config, static_cast<std::int64_t>(p.classes.size()));
  const auto tensors = safetensors::load(dir / "classifier.safetensors");
  torch::NoGradGuard no_grad;
  auto assign = [&](const std::string& name, torch::Tensor& target) {
    const auto it = tensors.find(name);
    if (it == tensors.end() || !it->second.sizes().equals(target.sizes())) {
      throw Error(ErrorCategory::kBadFile,
                  (dir / "classifier.safetensors").string() + ": tensor '" + name +
                      (it == tensors.end() ? "' is missing" : "' has the wrong shape"));
    }
    target.copy_(it->second);
  };
  for (auto& param : model->named_parameters(true)) assign(param.key(), param.value());
  for (auto& buffer : model->named_buffers(true)) assign(buffer.key(), buffer.value());
  p.encoder = model->encoder;
  p.encoder->eval();
  for (auto& param : p.encoder->parameters()) param.set_requires_grad(false);
  return p;
}

}  // namespace vla::train
