#include "vla/train/transfer_weights.h"

#include <torch/torch.h>

#include <filesystem>
#include <map>
#include <sstream>

#include "vla/core/error.h"
#include "vla/core/safetensors_torch.h"
#include "vla/policy/policy.h"
#include "vla/train/param_patterns.h"

namespace vla::train {
namespace {

std::string shape_text(const torch::Tensor& t) {
  std::ostringstream s;
  s << t.sizes();
  return s.str();
}

}  // namespace

std::size_t transfer_weights(policy::Policy& policy, const TransferConfig& config) {
  namespace fs = std::filesystem;
  const fs::path file = fs::path(config.from) / "model.safetensors";
  if (!fs::is_regular_file(file)) {
    throw_bad_config("transfer.from: " + config.from + " is not a checkpoint directory (no " +
                     "model.safetensors)");
  }
  if (config.modules.empty()) {
    throw_bad_config("transfer.modules is empty: name what to copy, e.g. [vision]");
  }
  const auto tensors = policy.state_tensors();
  std::vector<std::string> names;
  for (const auto& [name, t] : tensors) names.push_back(name);
  const std::vector<std::string> chosen = select_names(names, config.modules, "transfer.modules");
  const std::map<std::string, torch::Tensor> source = safetensors::load(file);
  std::map<std::string, torch::Tensor> mine(tensors.begin(), tensors.end());
  torch::NoGradGuard no_grad;
  for (const std::string& name : chosen) {
    const auto it = source.find(name);
    if (it == source.end()) {
      throw_bad_config("transfer: " + config.from + " has no tensor " + name);
    }
    torch::Tensor& dst = mine.at(name);
    if (!it->second.sizes().equals(dst.sizes())) {
      throw_bad_config("transfer: " + name + " is " + shape_text(it->second) + " in " +
                       config.from + ", " + shape_text(dst) + " in this policy");
    }
    dst.copy_(it->second.to(dst.dtype()));
  }
  return chosen.size();
}

}  // namespace vla::train
