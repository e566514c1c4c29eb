#include "vla/train/trainer.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include "vla/core/config.h"
#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/progress.h"
#include "vla/core/rng.h"
#include "vla/nn/training_memory.h"
#include "vla/text/bpe_trainer.h"
#include "vla/train/adamw.h"
#include "vla/train/batch_loader.h"
#include "vla/train/checkpoint.h"
#include "vla/train/example_source.h"
#include "vla/train/lr_schedule.h"
#include "vla/train/param_patterns.h"

namespace vla::train {
namespace fs = std::filesystem;

namespace {

torch::Tensor torch_rng_state() {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  return gen.get_state().clone();
}

void set_torch_rng_state(const torch::Tensor& state) {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(state);
}

// The seed streams of one run (mix_seed(seed, stream)).
constexpr std::uint64_t kStageStream = 100, kLoaderStream = 200, kLoraStream = 300,
                        kValStream = 400;

// The first key (dotted, under `prefix`) whose value differs between two configs, or "".
std::string first_difference(const nlohmann::json& have, const nlohmann::json& want,
                             const std::string& prefix) {
  if (want.is_object() && have.is_object()) {
    for (auto it = want.begin(); it != want.end(); ++it) {
      const std::string key = prefix + "." + it.key();
      if (!have.contains(it.key())) return key;
      if (std::string d = first_difference(have[it.key()], it.value(), key); !d.empty()) return d;
    }
    return "";
  }
  return have == want ? "" : prefix;
}

// The policy a run with `init` starts from: the checkpoint's weights, tokenizer and
// normalizers. Its architecture must be the recipe's, or the run would silently train
// something other than what the config says.
std::shared_ptr<policy::Policy> load_init_policy(const std::string& dir,
                                                 policy::PolicyConfig wanted) {
  if (!fs::is_directory(dir)) throw_bad_config("init: " + dir + " is not a checkpoint directory");
  auto loaded = std::const_pointer_cast<policy::Policy>(policy::Policy::load(dir));
  const policy::PolicyConfig& have = loaded->config();
  // What Policy::create resolves (policy.cpp) is not a difference of architecture.
  wanted.action_normalization = wanted.resolved_action_normalization();
  wanted.backbone.vocab_size = std::max(wanted.backbone.vocab_size, have.backbone.vocab_size);
  wanted.lora = have.lora;
  // How the JSON head decodes (samples, temperature, vote) is not architecture: the recipe's
  // settings replace the checkpoint's, so a fine-tuning round can change them.
  const policy::JsonHeadConfig decoding = wanted.json;
  wanted.json.samples = have.json.samples;
  wanted.json.temperature = have.json.temperature;
  wanted.json.vote = have.json.vote;
  const nlohmann::json h = config::to_json(have), w = config::to_json(wanted);
  if (const std::string key = first_difference(h, w, "policy"); !key.empty()) {
    std::string path = key.substr(std::string("policy").size());  // ".a.b" -> "/a/b"
    std::replace(path.begin(), path.end(), '.', '/');
    const nlohmann::json::json_pointer ptr(path);
    auto at = [&ptr](const nlohmann::json& j) {
      return j.contains(ptr) ? j.at(ptr).dump() : std::string("(absent)");
    };
    throw_bad_config("init: " + dir + " has " + key + " = " + at(h) + ", the recipe says " + at(w) +
                     " (init needs the same policy architecture)");
  }
  if (config::to_json(decoding) == config::to_json(have.json)) return loaded;
  wanted.json = decoding;
  const auto tok = fs::path(dir) / "tokenizer.json";
  auto policy = policy::Policy::create(wanted, fs::exists(tok) ? read_file(tok) : std::string());
  torch::NoGradGuard no_grad;
  auto from = loaded->state_tensors();
  auto to = policy->state_tensors();
  if (from.size() != to.size()) throw Error(ErrorCategory::kInternal, "init: tensor lists differ");
  for (std::size_t i = 0; i < to.size(); ++i) {
    if (from[i].first != to[i].first)
      throw Error(ErrorCategory::kInternal, "init: tensor '" + from[i].first + "' not matched");
    to[i].second.copy_(from[i].second);
  }
  return policy;
}

}  // namespace

struct Trainer::Impl {
  std::vector<StageConfig> stages;
  // Per stage, per data-mix entry: the split dataset.
  std::vector<std::vector<SplitSources>> sources;
  SampleSpec spec;

  // Current stage.
  std::unique_ptr<AdamW> optimizer;
  AdamW::Named trainable;
  std::vector<torch::Tensor> ema;  // shadows of `trainable` (ema.enabled)
  std::unique_ptr<MetricsLog> metrics;
  TrainerState state;
};

Trainer::Trainer(TrainConfig config, fs::path out_dir, TrainOptions options)
    : config_(std::move(config)),
      out_dir_(std::move(out_dir)),
      options_(std::move(options)),
      impl_(std::make_unique<Impl>()) {
  config_.validate();
  auto& m = *impl_;
  m.stages = config_.resolved_stages();
  const auto& pc = config_.policy;
  if (pc.cameras.size() > 1) {
    throw_bad_config("policy.cameras: datasets here hold one camera; give exactly one name");
  }
  m.spec.camera = pc.cameras.empty() ? "front" : pc.cameras[0];
  m.spec.continuous = pc.head != "json";
  m.spec.chunk_size = pc.chunk_size;
  m.spec.action_dim = pc.action_dim;
  m.spec.chunk_pad = config_.data.chunk_pad;
  // One open per distinct (kind, path): stages that share a dataset share its split.
  std::map<std::pair<std::string, std::string>, SplitSources> opened;
  for (const auto& stage : m.stages) {
    std::vector<SplitSources> mix;
    for (const auto& src : stage.data) {
      const auto key = std::make_pair(src.kind, src.path);
      if (opened.count(key) == 0) opened[key] = open_source(src, config_.data, m.spec);
      mix.push_back(opened[key]);
    }
    m.sources.push_back(std::move(mix));
  }
}

Trainer::~Trainer() = default;

TrainSummary Trainer::run() {
  auto& m = *impl_;
  torch::set_num_threads(config_.threads);
  nn::retain_training_memory();  // the steps' temporaries stay mapped between steps
  const auto say = [this](const std::string& line) {
    if (options_.progress) std::fprintf(stderr, "%s\n", line.c_str());
  };
  const bool resuming = options_.resume && has_checkpoint(out_dir_);
  if (options_.resume && !resuming) say("no checkpoint in " + out_dir_.string() + ": fresh start");
  if (!options_.resume && has_checkpoint(out_dir_)) {
    throw_invalid_argument(out_dir_.string() +
                           " already holds a training run; pass --resume to continue it or "
                           "choose another --out");
  }
  fs::create_directories(out_dir_);
  write_file_atomic(out_dir_ / "config.yaml", config::dump(config_));

  std::map<std::string, torch::Tensor> resume_tensors, ema_at_resume;
  bool mid_stage = false;  // resumed inside a stage: its optimizer state is restored
  if (resuming) {
    const fs::path dir = latest_checkpoint(out_dir_);
    auto loaded = read_trainer_state(dir);
    m.state = loaded.state;
    resume_tensors = std::move(loaded.tensors);
    if (m.state.stage >= static_cast<std::int64_t>(m.stages.size()) ||
        m.stages[m.state.stage].name != m.state.stage_name) {
      throw_bad_config("--resume: " + dir.string() + " was written in stage '" +
                       m.state.stage_name + "', which this config's stages do not have at index " +
                       std::to_string(m.state.stage));
    }
    // Policy::load gives a read-only policy; this one was created mutable (Policy::create) and
    // training owns it alone.
    policy_ = std::const_pointer_cast<policy::Policy>(policy::Policy::load(dir));
    // With EMA the policy files hold the EMA weights and the live ones ride in the state.
    torch::NoGradGuard g;
    for (auto& p : policy_->model()->named_parameters(true)) {
      auto it = resume_tensors.find("live/" + p.key());
      if (it == resume_tensors.end()) continue;
      ema_at_resume[p.key()] = p.value().detach().clone();
      p.value().detach().copy_(it->second);
    }
    mid_stage = m.state.stage_step > 0 && m.state.stage_step < m.stages[m.state.stage].steps;
    if (m.state.stage_step >= m.stages[m.state.stage].steps) {
      ++m.state.stage;  // the checkpoint closed its stage: start the next one
      m.state.stage_step = 0;
      m.state.cursor = 0;
    } else if (m.state.stage_step == 0) {
      mid_stage = false;
    }
    say("resuming from " + dir.string() + " at step " + std::to_string(m.state.step));
  } else if (!config_.init.empty()) {
    policy_ = load_init_policy(config_.init, config_.policy);
    say("starting from the weights of " + config_.init);
  } else {
    std::string tokenizer_json;
    const auto& tc = config_.tokenizer;
    if (!tc.path.empty()) {
      tokenizer_json = read_file(tc.path);
    } else if (config_.policy.use_instruction || config_.policy.head == "json" ||
               !m.sources.empty()) {
      std::vector<std::string> corpus;
      for (const auto& mix : m.sources) {
        for (const auto& s : mix) {
          auto t = s.train->texts();
          corpus.insert(corpus.end(), t.begin(), t.end());
        }
      }
      text::BpeTrainerConfig bpe;
      bpe.vocab_size = static_cast<std::size_t>(tc.vocab_size);
      bpe.special_tokens = {"<|endoftext|>"};
      tokenizer_json = text::train_bpe_tokenizer_json(corpus, bpe);
    }
    policy_ = policy::Policy::create(config_.policy, tokenizer_json, config_.seed);
    // Normalizers from the training halves of every continuous source (all stages).
    if (m.spec.continuous) {
      std::vector<float> chunks;
      std::vector<double> states;
      std::int64_t n = 0;
      std::vector<float> chunk;
      std::vector<double> st;
      std::set<const ExampleSource*> seen;
      for (const auto& mix : m.sources) {
        for (const auto& s : mix) {
          if (!seen.insert(s.train.get()).second) continue;
          const std::size_t size = s.train->size();
          const std::size_t stride = std::max<std::size_t>(1, size / 50000);
          for (std::size_t i = 0; i < size; i += stride) {
            if (!s.train->action_sample(i, chunk, st)) break;
            chunks.insert(chunks.end(), chunk.begin(), chunk.end());
            states.insert(states.end(), st.begin(), st.end());
            ++n;
          }
        }
      }
      if (n == 0) {
        throw_bad_config("policy.head '" + config_.policy.head +
                         "' needs continuous actions: give an episodes dataset");
      }
      torch::Tensor a = torch::tensor(chunks).view({n, m.spec.chunk_size, m.spec.action_dim});
      torch::Tensor s;
      if (config_.policy.state_dim > 0) {
        if (static_cast<std::int64_t>(states.size()) != n * config_.policy.state_dim) {
          throw_bad_config("policy.state_dim is " + std::to_string(config_.policy.state_dim) +
                           " but the episodes' states have " +
                           std::to_string(states.size() / static_cast<std::size_t>(n)) + " values");
        }
        s = torch::tensor(states, torch::kDouble).to(torch::kFloat).view({n, -1});
      }
      policy_->fit_normalizers(a, s);
    }
    if (!config_.transfer.from.empty()) {
      const std::size_t n = transfer_weights(*policy_, config_.transfer);
      say("copied " + std::to_string(n) + " tensors from " + config_.transfer.from);
    }
  }
  policy_->model()->train();
  m.metrics = std::make_unique<MetricsLog>(out_dir_ / "metrics.jsonl",
                                           resuming ? m.state.step : std::int64_t{-1});

  TrainSummary summary;
  const std::int64_t total_steps = config_.total_steps();
  std::optional<ProgressBar> bar;  // counts this run's steps, so the rate and ETA are honest
  if (options_.progress) bar.emplace("train", total_steps - m.state.step);
  double window_loss = 0;
  std::int64_t window_steps = 0;
  auto window_start = std::chrono::steady_clock::now();
  bool stopped = false;

  // Snapshot helpers.
  auto named_params = [this] {
    AdamW::Named out;
    for (const auto& p : policy_->model()->named_parameters(true))
      out.emplace_back(p.key(), p.value());
    return out;
  };
  auto checkpoint = [&]() {
    safetensors::NamedTensors tensors = m.optimizer->state();
    tensors.emplace_back("rng/torch", torch_rng_state());
    const bool ema = config_.ema.enabled && !m.ema.empty();
    if (ema) {
      for (const auto& [name, p] : m.trainable) tensors.emplace_back("live/" + name, p.detach());
    }
    m.state.optimizer_steps = m.optimizer->steps();
    m.state.trainable.clear();
    for (const auto& [name, p] : m.trainable) m.state.trainable.push_back(name);
    auto save_policy = [&](const fs::path& dir) {
      if (ema) {  // the exported weights are the EMA ones; the live ones ride in the state
        torch::NoGradGuard g;
        std::vector<torch::Tensor> live;
        for (std::size_t i = 0; i < m.trainable.size(); ++i) {
          live.push_back(m.trainable[i].second.detach().clone());
          m.trainable[i].second.detach().copy_(m.ema[i]);
        }
        policy_->save(dir);
        for (std::size_t i = 0; i < m.trainable.size(); ++i) {
          m.trainable[i].second.detach().copy_(live[i]);
        }
      } else {
        policy_->save(dir);
      }
      m.metrics->write_plots(dir);
    };
    summary.checkpoint =
        write_checkpoint(out_dir_, save_policy, m.state, tensors, config_.keep_checkpoints);
    m.metrics->write_plots(out_dir_);
  };

  auto batch_loss = [&](const LoaderBatch& b, std::size_t source_index,
                        const std::vector<SplitSources>& mix) {
    std::vector<Observation> obs;
    std::vector<std::string> texts;
    std::vector<torch::Tensor> actions;
    for (const auto& e : b.examples) {
      obs.push_back(e.observation);
      texts.push_back(e.text);
      if (!e.actions.empty()) {
        actions.push_back(torch::tensor(e.actions).view({m.spec.chunk_size, m.spec.action_dim}));
      }
    }
    if (mix[source_index].train->kind() == "qa") {
      return policy_->text_loss(policy_->make_text_batch(obs, texts));
    }
    if (m.spec.continuous) return policy_->loss(policy_->make_batch(obs, actions));
    return policy_->loss(policy_->make_batch(obs, {}, texts));
  };

  auto validate = [&](std::int64_t stage_index) {
    const auto& mix = m.sources[stage_index];
    const auto batch = static_cast<std::size_t>(m.stages[stage_index].batch_size);
    if (config_.data.val_batches == 0) return MetricsRecord::kNone;
    torch::NoGradGuard no_grad;
    const torch::Tensor rng = torch_rng_state();
    torch::manual_seed(mix_seed(config_.seed, kValStream));
    policy_->model()->eval();
    double sum = 0;
    int count = 0;
    for (std::size_t s = 0; s < mix.size(); ++s) {
      const auto& test = *mix[s].test;
      const std::size_t limit = std::min<std::size_t>(
          test.size(), static_cast<std::size_t>(config_.data.val_batches) * batch);
      for (std::size_t start = 0; start < limit; start += batch) {
        LoaderBatch b;
        for (std::size_t i = start; i < std::min(limit, start + batch); ++i) {
          b.examples.push_back(test.get(i));
        }
        sum += batch_loss(b, s, mix).item<double>();
        ++count;
      }
    }
    policy_->model()->train();
    set_torch_rng_state(rng);
    return count > 0 ? sum / count : MetricsRecord::kNone;
  };

  for (; m.state.stage < static_cast<std::int64_t>(m.stages.size()) && !stopped; ++m.state.stage) {
    const std::int64_t si = m.state.stage;
    const StageConfig& stage = m.stages[si];
    m.state.stage_name = stage.name;
    const std::string key = "stages[" + std::to_string(si) + "]";
    StageReport report;
    report.name = stage.name;
    report.steps = stage.steps;
    std::vector<std::string> names;
    if (mid_stage) {
      names = m.state.trainable;
    } else {
      torch::manual_seed(mix_seed(config_.seed, kStageStream + static_cast<std::uint64_t>(si)));
      std::set<std::string> adapter;
      if (stage.lora.enabled()) {
        report.lora_layers =
            policy_->enable_lora(stage.lora, mix_seed(config_.seed, kLoraStream + si));
        for (const auto& [n, p] : named_params()) {
          if (p.requires_grad()) adapter.insert(n);
        }
      }
      std::vector<std::string> all;
      for (const auto& [n, p] : named_params()) all.push_back(n);
      std::vector<std::string> selected;
      if (!stage.lora.enabled() || !stage.trainable.empty()) {
        selected = select_names(all, stage.trainable, key + ".trainable");
      }
      std::set<std::string> chosen(selected.begin(), selected.end());
      chosen.insert(adapter.begin(), adapter.end());
      for (const auto& n : all) {
        if (chosen.count(n)) names.push_back(n);
      }
    }
    {
      const std::set<std::string> chosen(names.begin(), names.end());
      m.trainable.clear();
      for (auto& [n, p] : named_params()) {
        const bool train = chosen.count(n) > 0;
        p.set_requires_grad(train);
        p.mutable_grad() = torch::Tensor();
        if (train) m.trainable.emplace_back(n, p);
      }
      if (m.trainable.size() != chosen.size()) {
        throw_bad_file("--resume: the checkpoint's trainable parameters do not match the model");
      }
    }
    if (m.trainable.empty()) throw_bad_config(key + ": no trainable parameters");
    const auto& betas = config_.optim.betas;
    m.optimizer = std::make_unique<AdamW>(
        m.trainable,
        AdamW::Options{betas[0], betas[1], config_.optim.eps, config_.optim.weight_decay});
    m.ema.clear();
    if (config_.ema.enabled) {
      for (const auto& [n, p] : m.trainable) m.ema.push_back(p.detach().clone());
    }
    if (mid_stage) {
      const std::string source = "resume checkpoint trainer_state.safetensors";
      m.optimizer->load_state(resume_tensors, m.state.optimizer_steps, source);
      if (config_.ema.enabled) {
        for (std::size_t i = 0; i < m.trainable.size(); ++i) {
          auto it = ema_at_resume.find(m.trainable[i].first);
          if (it == ema_at_resume.end()) {
            throw_bad_file(source + ": 'live/" + m.trainable[i].first +
                           "' is missing (was the run started with ema.enabled: false?)");
          }
          m.ema[i] = it->second;
        }
      }
      auto rng = resume_tensors.find("rng/torch");
      if (rng == resume_tensors.end()) throw_bad_file(source + ": 'rng/torch' is missing");
      set_torch_rng_state(rng->second);
      mid_stage = false;
    } else {
      m.state.stage_step = 0;
      m.state.cursor = 0;
    }
    report.parameters = policy_->parameters();
    say("stage " + std::to_string(si + 1) + "/" + std::to_string(m.stages.size()) + " '" +
        stage.name + "': " + std::to_string(stage.steps) + " steps, " +
        report.parameters.to_string() +
        (report.lora_layers.empty()
             ? std::string()
             : ", LoRA on " + std::to_string(report.lora_layers.size()) + " layers"));
    summary.stages.push_back(report);

    const auto& mix = m.sources[si];
    BatchLoader::Sources train_sources;
    std::vector<double> weights;
    for (std::size_t s = 0; s < mix.size(); ++s) {
      train_sources.push_back(mix[s].train);
      weights.push_back(stage.data[s].weight);
    }
    BatchLoader::Options lo;
    lo.batch_size = stage.batch_size;
    lo.workers = config_.data.workers;
    lo.queue_depth = config_.data.queue_depth;
    lo.seed = mix_seed(config_.seed, kLoaderStream + static_cast<std::uint64_t>(si));
    lo.augment = config_.data.augment;
    BatchLoader loader(train_sources, weights, lo, m.state.cursor);

    while (m.state.stage_step < stage.steps) {
      const double lr = learning_rate(stage.schedule, stage.lr, m.state.stage_step, stage.steps);
      m.optimizer->zero_grad();
      double loss_sum = 0;
      for (std::int64_t a = 0; a < stage.grad_accum; ++a) {
        const LoaderBatch b = loader.next();
        torch::Tensor loss = batch_loss(b, b.source, mix);
        if (!std::isfinite(loss.item<double>())) {
          throw_invalid_argument("training diverged at step " + std::to_string(m.state.step + 1) +
                                 " (loss " + std::to_string(loss.item<double>()) +
                                 "); lower optim.lr or raise optim.clip_grad_norm");
        }
        (loss / static_cast<double>(stage.grad_accum)).backward();
        loss_sum += loss.item<double>();
      }
      const double grad_norm = clip_grad_norm(m.trainable, config_.optim.clip_grad_norm);
      m.optimizer->step(lr);
      if (!m.ema.empty()) {
        torch::NoGradGuard g;
        const double n = static_cast<double>(m.optimizer->steps());
        const double d = std::min(config_.ema.decay, (1.0 + n) / (10.0 + n));
        for (std::size_t i = 0; i < m.ema.size(); ++i) {
          m.ema[i].mul_(d).add_(m.trainable[i].second.detach(), 1.0 - d);
        }
      }
      ++m.state.step;
      ++m.state.stage_step;
      m.state.cursor = loader.cursor();
      const double loss = loss_sum / static_cast<double>(stage.grad_accum);
      window_loss += loss;
      ++window_steps;
      if (bar) {
        bar->set_field("loss", loss);
        bar->advance();
      }
      const bool stage_end = m.state.stage_step == stage.steps;
      const bool stop_now =
          options_.stop_after_step >= 0 && m.state.step >= options_.stop_after_step;
      if (m.state.step % config_.log_every == 0 || stage_end || stop_now) {
        const double secs =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - window_start).count();
        MetricsRecord r;
        r.step = m.state.step;
        r.stage = stage.name;
        r.loss = window_loss / static_cast<double>(window_steps);
        r.lr = lr;
        r.grad_norm = grad_norm;
        r.examples_per_s =
            secs > 0
                ? static_cast<double>(window_steps * stage.batch_size * stage.grad_accum) / secs
                : MetricsRecord::kNone;
        m.metrics->append(r);
        if (options_.on_metrics) options_.on_metrics(r);
        if (!std::isfinite(summary.first_loss)) summary.first_loss = r.loss;
        summary.last_loss = r.loss;
        if (bar && std::isfinite(r.examples_per_s)) bar->set_field("ex/s", r.examples_per_s);
        window_loss = 0;
        window_steps = 0;
        window_start = std::chrono::steady_clock::now();
      }
      if ((config_.eval_every > 0 && m.state.step % config_.eval_every == 0) || stage_end) {
        MetricsRecord r;
        r.step = m.state.step;
        r.stage = stage.name;
        r.val_loss = validate(si);
        if (std::isfinite(r.val_loss)) {
          m.metrics->append(r);
          if (options_.on_metrics) options_.on_metrics(r);
          summary.last_val_loss = r.val_loss;
          if (bar) bar->set_field("val", r.val_loss);
        }
      }
      const bool last = stage_end && si + 1 == static_cast<std::int64_t>(m.stages.size());
      if ((config_.checkpoint_every > 0 && m.state.step % config_.checkpoint_every == 0) || last ||
          stop_now) {
        checkpoint();
      }
      if (stop_now) {
        stopped = true;
        break;
      }
    }
    if (stopped) break;
  }
  if (bar) bar->finish();
  summary.steps = m.state.step;
  return summary;
}

}  // namespace vla::train
