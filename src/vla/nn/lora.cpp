#include "vla/nn/lora.h"

#include <cstdio>
#include <set>

#include "vla/core/error.h"
#include "vla/core/rng_torch.h"

namespace vla::nn {
namespace {

bool glob_match(const char* pattern, const char* text) {
  if (*pattern == '\0') return *text == '\0';
  if (*pattern == '*') {
    for (const char* t = text;; ++t) {
      if (glob_match(pattern + 1, t)) return true;
      if (*t == '\0') return false;
    }
  }
  return *text != '\0' && *pattern == *text && glob_match(pattern + 1, text + 1);
}

bool ends_with_components(const std::string& path, const std::string& suffix) {
  if (suffix.size() > path.size()) return false;
  if (path.compare(path.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
  return suffix.size() == path.size() || path[path.size() - suffix.size() - 1] == '.';
}

const std::set<std::string> kAttention = {"q_proj", "k_proj", "v_proj", "o_proj"};
const std::set<std::string> kMlp = {"gate_proj", "up_proj", "down_proj", "fc1", "fc2"};

std::string last_component(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

bool under(const std::string& path, const std::string& prefix) {
  return path.rfind(prefix, 0) == 0 || path.find("." + prefix) != std::string::npos;
}

}  // namespace

void LoraConfig::validate() const {
  if (rank < 0)
    throw_bad_config("lora.rank must be >= 0 (0 = no adapters), got " + std::to_string(rank));
  if (rank == 0) return;  // disabled: the other fields are not used
  if (alpha <= 0) throw_bad_config("lora.alpha must be positive");
  if (dropout < 0.0 || dropout >= 1.0) throw_bad_config("lora.dropout must be in [0, 1)");
  if (num_experts <= 0) throw_bad_config("lora.num_experts must be >= 1");
  if (target_modules.empty()) throw_bad_config("lora.target_modules is empty");
  parse_lora_bias(bias);
}

LoraBias parse_lora_bias(const std::string& name) {
  if (name == "none") return LoraBias::kNone;
  if (name == "all") return LoraBias::kAll;
  if (name == "lora_only") return LoraBias::kLoraOnly;
  throw_bad_config("lora.bias must be none, all or lora_only, got '" + name + "'");
}

std::string to_string(LoraBias bias) {
  switch (bias) {
    case LoraBias::kNone:
      return "none";
    case LoraBias::kAll:
      return "all";
    case LoraBias::kLoraOnly:
      return "lora_only";
  }
  return "none";
}

bool matches_target(const std::string& path, const std::vector<std::string>& patterns) {
  bool layer_group = false, layer_ok = false;    // language_layers / vision_layers
  bool module_group = false, module_ok = false;  // attention_modules / mlp_modules
  const std::string leaf = last_component(path);
  for (const auto& p : patterns) {
    if (p == "language_layers") {
      layer_group = true;
      layer_ok = layer_ok || under(path, "model.layers.");
    } else if (p == "vision_layers") {
      layer_group = true;
      layer_ok = layer_ok || under(path, "vision.");
    } else if (p == "attention_modules") {
      module_group = true;
      module_ok = module_ok || kAttention.count(leaf) > 0;
    } else if (p == "mlp_modules") {
      module_group = true;
      module_ok = module_ok || kMlp.count(leaf) > 0;
    } else if (p.find('*') != std::string::npos) {
      if (glob_match(p.c_str(), path.c_str())) return true;
    } else if (ends_with_components(path, p)) {
      return true;
    }
  }
  if (layer_group && module_group) return layer_ok && module_ok;
  return (layer_group && layer_ok) || (module_group && module_ok);
}

std::vector<std::string> apply_lora(torch::nn::Module& root, const LoraConfig& config,
                                    std::uint64_t seed) {
  config.validate();
  if (!config.enabled()) throw_bad_config("lora.rank is 0 (adapters disabled): nothing to apply");
  const LoraBias bias_mode = parse_lora_bias(config.bias);
  // Adapter A initialisation is reproducible: drawn from `seed` alone (libtorch's global
  // generator is left alone).
  const TorchGeneratorScope scope(make_torch_generator(seed));
  std::vector<std::string> adapted;
  std::set<const torch::nn::Module*> adapted_modules;
  for (const auto& item : root.named_modules("", /*include_self=*/false)) {
    auto* linear = dynamic_cast<LinearImpl*>(item.value().get());
    if (linear == nullptr || !matches_target(item.key(), config.target_modules)) continue;
    linear->add_adapter({config.rank, config.alpha, config.dropout, config.num_experts});
    adapted.push_back(item.key());
    adapted_modules.insert(linear);
  }
  if (adapted.empty()) {
    std::string list;
    for (const auto& p : config.target_modules) list += (list.empty() ? "" : ", ") + p;
    throw_bad_config("lora.target_modules [" + list + "] matched no Linear layer");
  }
  // Freeze the base; then re-enable adapters and the biases the bias mode asks for.
  for (auto& p : root.parameters()) p.set_requires_grad(false);
  for (const auto& item : root.named_modules("", false)) {
    const bool is_adapted = adapted_modules.count(item.value().get()) > 0;
    for (auto& param : item.value()->named_parameters(/*recurse=*/false)) {
      const std::string& name = param.key();
      const bool adapter = name.rfind("lora_", 0) == 0;
      const bool bias = name == "bias";
      bool train = adapter;
      if (bias && bias_mode == LoraBias::kAll) train = true;
      if (bias && bias_mode == LoraBias::kLoraOnly && is_adapted) train = true;
      param.value().set_requires_grad(train);
    }
  }
  // The scale head of MoE-LoRA is a submodule of the adapted layer: it trains with the adapter.
  for (const auto& item : root.named_modules("", false)) {
    if (adapted_modules.count(item.value().get()) == 0) continue;
    for (auto& p : item.value()->named_parameters(true)) {
      if (p.key().rfind("lora_", 0) == 0) p.value().set_requires_grad(true);
    }
  }
  return adapted;
}

std::vector<std::string> add_language_lora(torch::nn::Module& root, const LoraConfig& config,
                                           std::uint64_t seed) {
  config.validate();
  if (!config.enabled()) throw_bad_config("language_lora.rank is 0: nothing to add");
  if (config.num_experts != 1 || config.bias != "none") {
    throw_bad_config(
        "language_lora: one expert and bias 'none' (the gate between the two adapters is the "
        "mixture)");
  }
  const TorchGeneratorScope scope(make_torch_generator(seed));
  std::vector<std::string> adapted;
  for (const auto& item : root.named_modules("", /*include_self=*/false)) {
    auto* linear = dynamic_cast<LinearImpl*>(item.value().get());
    if (linear == nullptr || !matches_target(item.key(), config.target_modules)) continue;
    if (!linear->has_adapter() || linear->is_moe()) continue;
    linear->add_language_adapter({config.rank, config.alpha, config.dropout, 1});
    adapted.push_back(item.key());
  }
  if (adapted.empty()) {
    std::string list;
    for (const auto& p : config.target_modules) list += (list.empty() ? "" : ", ") + p;
    throw_bad_config("language_lora.target_modules [" + list +
                     "] matched no layer with a (plain) action LoRA adapter: train one first "
                     "(lora)");
  }
  for (const auto& p : root.named_parameters(true)) {
    const std::string& name = p.key();
    p.value().set_requires_grad(name.find("lora_lang_") != std::string::npos ||
                                name.find("lora_gate.") != std::string::npos);
  }
  return adapted;
}

void merge_lora(torch::nn::Module& root) {
  for (const auto& m : root.modules(true)) {
    if (auto* l = dynamic_cast<LinearImpl*>(m.get());
        l && l->has_adapter() && !l->is_moe() && !l->is_gated())
      l->merge();
  }
}

void unmerge_lora(torch::nn::Module& root) {
  for (const auto& m : root.modules(true)) {
    if (auto* l = dynamic_cast<LinearImpl*>(m.get()); l && l->has_adapter()) l->unmerge();
  }
}

std::int64_t lora_parameter_count(std::int64_t in, std::int64_t out, const LoraConfig& c) {
  if (c.num_experts == 1) return c.rank * (in + out);
  return c.num_experts * c.rank * (in + out) + c.num_experts * (in + 1);
}

ParameterReport parameter_report(const torch::nn::Module& root) {
  ParameterReport report;
  for (const auto& p : root.named_parameters(true)) {
    const std::int64_t n = p.value().numel();
    report.total += n;
    if (p.value().requires_grad()) report.trainable += n;
    if (p.key().find("lora_") != std::string::npos) report.adapter += n;
  }
  return report;
}

std::string human_count(std::int64_t n) {
  char buf[32];
  if (n >= 1000000) {
    std::snprintf(buf, sizeof buf, "%.2fM", n / 1e6);
  } else if (n >= 1000) {
    std::snprintf(buf, sizeof buf, "%.1fK", n / 1e3);
  } else {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(n));
  }
  return buf;
}

std::string ParameterReport::to_string() const {
  char pct[32];
  std::snprintf(pct, sizeof pct, "%.2f%%", trainable_percent());
  return "total " + human_count(total) + ", trainable " + human_count(trainable) + " (" + pct +
         "), adapter " + human_count(adapter);
}

}  // namespace vla::nn
