#include "vla/train/initial_policy.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "vla/core/config.h"
#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/policy/heads/registry.h"
#include "vla/text/bpe_trainer.h"

namespace vla::train {
namespace fs = std::filesystem;

namespace {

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

// The tokenizer.json text a fresh policy gets: tokenizer.path's, or one trained on the texts of
// every source (empty when the policy reads and writes no text).
std::string fresh_tokenizer_json(const TrainConfig& config,
                                 const std::vector<std::vector<SplitSources>>& sources) {
  const auto& tc = config.tokenizer;
  if (!tc.path.empty()) return read_file(tc.path);
  const bool writes_text = policy::describe_head(config.policy.head).emits_commands;
  if (!config.policy.use_instruction && !writes_text && sources.empty()) return "";
  std::vector<std::string> corpus;
  for (const auto& mix : sources) {
    for (const auto& s : mix) {
      auto t = s.train->texts();
      corpus.insert(corpus.end(), t.begin(), t.end());
    }
  }
  text::BpeTrainerConfig bpe;
  bpe.vocab_size = static_cast<std::size_t>(tc.vocab_size);
  bpe.special_tokens = {"<|endoftext|>"};
  return text::train_bpe_tokenizer_json(corpus, bpe);
}

// Normalizers from the training halves of every continuous source (all stages).
void fit_normalizers(policy::Policy& policy, const TrainConfig& config,
                     const std::vector<std::vector<SplitSources>>& sources,
                     const SampleSpec& spec) {
  std::vector<float> chunks;
  std::vector<double> states;
  std::int64_t n = 0;
  std::vector<float> chunk;
  std::vector<double> st;
  std::set<const ExampleSource*> seen;
  for (const auto& mix : sources) {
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
    throw_bad_config("policy.head '" + config.policy.head +
                     "' needs continuous actions: give an episodes dataset");
  }
  torch::Tensor a = torch::tensor(chunks).view({n, spec.chunk_size, spec.action_dim});
  torch::Tensor s;
  const std::int64_t dim = config.policy.state_dim, aux = config.policy.aux_state_dims;
  if (dim > 0 || aux > 0) {
    const auto per = static_cast<std::int64_t>(states.size()) / n;
    // With aux_state_dims the episodes must carry the targets (training needs them).
    if (per * n != static_cast<std::int64_t>(states.size()) || per != dim + aux) {
      throw_bad_config("policy.state_dim is " + std::to_string(dim) +
                       (aux > 0 ? " and policy.aux_state_dims " + std::to_string(aux) +
                                      " (the targets come after the state)"
                                : std::string()) +
                       " but the episodes' states have " + std::to_string(per) + " values");
    }
    s = torch::tensor(states, torch::kDouble).to(torch::kFloat).view({n, -1});
  }
  policy.fit_normalizers(a, s);
}

}  // namespace

// Its architecture must be the recipe's, or the run would silently train something other than
// what the config says.
std::shared_ptr<policy::Policy> load_init_policy(const std::string& dir,
                                                 policy::PolicyConfig wanted) {
  if (!fs::is_directory(dir)) throw_bad_config("init: " + dir + " is not a checkpoint directory");
  std::shared_ptr<policy::Policy> loaded = policy::Policy::load_for_training(dir);
  const policy::PolicyConfig& have = loaded->config();
  // What Policy::create resolves (policy.cpp) is not a difference of architecture.
  wanted.action_normalization = wanted.resolved_action_normalization();
  wanted.backbone.vocab_size = std::max(wanted.backbone.vocab_size, have.backbone.vocab_size);
  wanted.lora = have.lora;
  wanted.language_lora = have.language_lora;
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

std::shared_ptr<policy::Policy> create_fresh_policy(
    const TrainConfig& config, const std::vector<std::vector<SplitSources>>& sources,
    const SampleSpec& spec) {
  auto policy =
      policy::Policy::create(config.policy, fresh_tokenizer_json(config, sources), config.seed);
  if (spec.continuous) fit_normalizers(*policy, config, sources, spec);
  return policy;
}

}  // namespace vla::train
