#include "vla/sim/worlds/loco/loco_controller.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "vla/core/error.h"
#include "vla/core/safetensors.h"

namespace vla::sim::loco {
namespace {

[[noreturn]] void bad(const std::filesystem::path& path, const std::string& what) {
  throw Error(ErrorCategory::kBadFile, "low-level controller " + path.string() + ": " + what);
}

std::vector<float> floats(const safetensors::File& f, const std::string& name,
                          const std::filesystem::path& path) {
  if (!f.contains(name)) bad(path, "no tensor '" + name + "'");
  const auto& t = f.tensor(name);
  if (t.dtype != safetensors::Dtype::kF32) bad(path, "'" + name + "' is not float32");
  std::vector<float> v(static_cast<std::size_t>(t.numel()));
  std::memcpy(v.data(), t.bytes.data(), v.size() * sizeof(float));
  return v;
}

std::string meta(const safetensors::File& f, const std::string& key,
                 const std::filesystem::path& path) {
  const auto it = f.metadata().find(key);
  if (it == f.metadata().end()) bad(path, "no metadata key '" + key + "'");
  return it->second;
}

}  // namespace

GaitController GaitController::load(const std::filesystem::path& path) {
  const safetensors::File f = safetensors::File::open(path);
  if (meta(f, "activation", path) != "elu") {
    bad(path, "activation '" + meta(f, "activation", path) + "' (only elu is supported)");
  }
  GaitController c;
  try {
    c.clip_ = std::stof(meta(f, "obs_clip", path));
  } catch (const std::logic_error&) {
    bad(path, "obs_clip '" + meta(f, "obs_clip", path) + "' is not a number");
  }
  int in = kGaitObservationDim;
  for (int i = 0;; ++i) {
    const std::string w = "layers." + std::to_string(i) + ".weight";
    if (!f.contains(w)) break;
    const auto& shape = f.tensor(w).shape;
    if (shape.size() != 2 || shape[1] != in) {
      bad(path, "'" + w + "' must be [out, " + std::to_string(in) + "]");
    }
    c.weights_.push_back(floats(f, w, path));
    c.biases_.push_back(floats(f, "layers." + std::to_string(i) + ".bias", path));
    if (static_cast<std::int64_t>(c.biases_.back().size()) != shape[0]) {
      bad(path, "layers." + std::to_string(i) + ".bias does not match its weight");
    }
    c.in_.push_back(in);
    c.out_.push_back(static_cast<int>(shape[0]));
    in = static_cast<int>(shape[0]);
  }
  if (c.weights_.empty()) bad(path, "no layers (expected layers.0.weight, ...)");
  if (in != kGaitActionDim) {
    bad(path, "its last layer gives " + std::to_string(in) + " values; the loco legs take " +
                  std::to_string(kGaitActionDim));
  }
  c.mean_ = floats(f, "obs_mean", path);
  c.std_ = floats(f, "obs_std", path);
  if (c.mean_.size() != kGaitObservationDim || c.std_.size() != kGaitObservationDim) {
    bad(path, "obs_mean/obs_std must have " + std::to_string(kGaitObservationDim) + " values");
  }
  for (float s : c.std_) {
    if (!(s > 0.0f)) bad(path, "obs_std has a value that is not positive");
  }
  return c;
}

GaitAction GaitController::act(const GaitObservation& obs) const {
  a_.assign(obs.size(), 0.0f);
  for (std::size_t k = 0; k < obs.size(); ++k) {
    a_[k] = std::clamp((obs[k] - mean_[k]) / std_[k], -clip_, clip_);
  }
  for (std::size_t l = 0; l < weights_.size(); ++l) {
    b_.assign(static_cast<std::size_t>(out_[l]), 0.0f);
    const float* w = weights_[l].data();
    for (int o = 0; o < out_[l]; ++o) {
      float s = biases_[l][o];
      for (int i = 0; i < in_[l]; ++i) s += w[static_cast<std::size_t>(o) * in_[l] + i] * a_[i];
      b_[o] = l + 1 < weights_.size() && s < 0.0f ? std::expm1(s) : s;  // ELU between layers
    }
    a_.swap(b_);
  }
  GaitAction out{};
  std::copy(a_.begin(), a_.end(), out.begin());
  return out;
}

}  // namespace vla::sim::loco
