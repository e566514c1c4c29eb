#include "vla/train/transfer_weights.h"

#include <torch/torch.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/safetensors_torch.h"
#include "vla/policy/policy.h"
#include "vla/text/hf_tokenizer.h"
#include "vla/train/param_patterns.h"

namespace vla::train {
namespace {

std::string shape_text(const torch::Tensor& t) {
  std::ostringstream s;
  s << t.sizes();
  return s.str();
}

// Rows of a token embedding (or an LM head) are indexed by token id, so they mean the same only
// under the same vocabulary: two BPE tokenizers trained on different texts number their merges
// differently, and a copied embedding would then silently give each id another token's vector.
bool indexed_by_token_id(const std::string& name) {
  return name.find("embed_tokens") != std::string::npos ||
         name.find("lm_head") != std::string::npos;
}

// Throws unless `policy` reads text with the same vocabulary (id for id) as the checkpoint;
// `tensor` is the first token-indexed tensor selected, named in the message.
void require_same_vocabulary(const policy::Policy& policy, const std::filesystem::path& from,
                             const std::string& tensor) {
  const std::filesystem::path file = from / "tokenizer.json";
  const std::string hint = "; set tokenizer.path: " + file.string() + " to read text as it does";
  const text::Tokenizer* mine = policy.tokenizer();
  if (!mine || !std::filesystem::is_regular_file(file)) {
    throw_bad_config(
        "transfer: " + tensor + " is a token embedding, but " +
        (mine ? from.string() + " has no tokenizer.json" : "this policy has no tokenizer" + hint));
  }
  const auto theirs = text::HfTokenizer::from_json(read_file(file));
  // Over the ids both know: a vocabulary that only grew keeps the rows of the old ids.
  const std::size_t n = std::min(theirs->vocab_size(), mine->vocab_size());
  for (std::size_t id = 0; id < n; ++id) {
    const auto i = static_cast<text::TokenId>(id);
    if (theirs->token_text(i) != mine->token_text(i)) {
      throw_bad_config("transfer: " + tensor + " is a token embedding, but token id " +
                       std::to_string(id) + " is \"" + mine->token_text(i) + "\" here and \"" +
                       theirs->token_text(i) + "\" in " + file.string() + hint);
    }
  }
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
  const auto token_indexed = std::find_if(chosen.begin(), chosen.end(), indexed_by_token_id);
  if (token_indexed != chosen.end()) require_same_vocabulary(policy, config.from, *token_indexed);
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
    // A diverged source run would seed this one with NaN (Policy::load refuses such
    // checkpoints for the same reason; this path reads the file directly).
    if (it->second.is_floating_point() && !torch::isfinite(it->second).all().item<bool>()) {
      throw_bad_file("transfer: " + file.string() + ": tensor '" + name +
                     "' holds NaN or Inf values");
    }
    dst.copy_(it->second.to(dst.dtype()));
  }
  return chosen.size();
}

}  // namespace vla::train
