#include "vla/sim/mlp_actor.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "vla/core/error.h"
#include "vla/core/safetensors.h"

namespace vla::sim {
namespace {

// A float32 tensor of the expected shape, copied out of the mapped file.
std::vector<float> read_f32(const safetensors::File& file, const std::string& name,
                            const std::vector<std::int64_t>& shape) {
  if (!file.contains(name))
    throw_bad_file(file.source() + ": actor tensor '" + name + "' is missing");
  const safetensors::TensorView& view = file.tensor(name);
  if (view.dtype != safetensors::Dtype::kF32 || view.shape != shape) {
    std::string want;
    for (auto d : shape) want += (want.empty() ? "" : ", ") + std::to_string(d);
    throw_bad_file(file.source() + ": actor tensor '" + name + "' must be F32 [" + want + "]");
  }
  std::vector<float> out(static_cast<std::size_t>(view.numel()));
  std::memcpy(out.data(), view.bytes.data(), view.bytes.size());
  return out;
}

std::string actor_metadata(const safetensors::File& file, const std::string& key) {
  const auto it = file.metadata().find(key);
  if (it == file.metadata().end())
    throw_bad_file(file.source() + ": actor metadata '" + key + "' is missing");
  return it->second;
}

// A metadata value that must be a number ("5", "48").
double actor_metadata_number(const safetensors::File& file, const std::string& key) {
  const std::string text = actor_metadata(file, key);
  try {
    return std::stod(text);
  } catch (const std::exception&) {
    throw_bad_file(file.source() + ": actor metadata '" + key + "' is not a number: " + text);
  }
}

}  // namespace

MlpActor MlpActor::load(const std::filesystem::path& path) {
  const safetensors::File file = safetensors::File::open(path);
  if (actor_metadata(file, "activation") != "elu") {
    throw_bad_file(path.string() + ": actor activation '" + actor_metadata(file, "activation") +
                   "' is not supported (only elu)");
  }
  MlpActor a;
  a.obs_clip_ = static_cast<float>(actor_metadata_number(file, "obs_clip"));
  a.observation_dim_ = static_cast<int>(actor_metadata_number(file, "observation_dim"));
  a.action_dim_ = static_cast<int>(actor_metadata_number(file, "action_dim"));
  a.obs_mean_ = read_f32(file, "obs_mean", {a.observation_dim_});
  a.obs_std_ = read_f32(file, "obs_std", {a.observation_dim_});
  int width = a.observation_dim_;
  for (int i = 0; file.contains("layers." + std::to_string(i) + ".weight"); ++i) {
    const std::string prefix = "layers." + std::to_string(i);
    const auto& shape = file.tensor(prefix + ".weight").shape;
    Layer layer;
    layer.in = width;
    layer.out = shape.size() == 2 ? static_cast<int>(shape[0]) : 0;
    layer.weight = read_f32(file, prefix + ".weight", {layer.out, layer.in});
    layer.bias = read_f32(file, prefix + ".bias", {layer.out});
    width = layer.out;
    a.layers_.push_back(std::move(layer));
  }
  if (a.layers_.empty() || width != a.action_dim_) {
    throw_bad_file(path.string() + ": the actor's last layer must have action_dim = " +
                   std::to_string(a.action_dim_) + " outputs");
  }
  return a;
}

std::vector<float> MlpActor::act(const std::vector<float>& obs) const {
  const std::size_t d = static_cast<std::size_t>(observation_dim_);
  if (obs.size() % d != 0) {
    throw_invalid_argument("MlpActor::act: " + std::to_string(obs.size()) +
                           " observation values are not a multiple of " + std::to_string(d));
  }
  const std::size_t batch = obs.size() / d;
  std::vector<float> out;
  out.reserve(batch * static_cast<std::size_t>(action_dim_));
  std::vector<float> x, y;
  for (std::size_t b = 0; b < batch; ++b) {
    x.resize(d);
    for (std::size_t k = 0; k < d; ++k) {
      x[k] = std::clamp((obs[b * d + k] - obs_mean_[k]) / obs_std_[k], -obs_clip_, obs_clip_);
    }
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      const Layer& layer = layers_[l];
      y.assign(layer.bias.begin(), layer.bias.end());
      for (int o = 0; o < layer.out; ++o) {
        const float* w = layer.weight.data() + static_cast<std::size_t>(o) * layer.in;
        float sum = 0;
        for (int k = 0; k < layer.in; ++k) sum += w[k] * x[k];
        y[o] += sum;
      }
      if (l + 1 < layers_.size()) {
        for (float& v : y) v = v > 0 ? v : std::expm1(v);
      }
      x.swap(y);
    }
    out.insert(out.end(), x.begin(), x.end());
  }
  return out;
}

}  // namespace vla::sim
