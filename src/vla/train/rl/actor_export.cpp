#include "vla/train/rl/actor_export.h"

#include <cstdio>

namespace vla::train::rl {

void export_actor(const std::filesystem::path& path, ActorCritic& model,
                  const ObsNormalizer& normalizer) {
  safetensors::NamedTensors tensors;
  const auto& layers = model->actor()->layers();
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const std::string prefix = "layers." + std::to_string(i);
    tensors.emplace_back(prefix + ".weight", layers[i]->weight.detach().to(torch::kFloat32));
    tensors.emplace_back(prefix + ".bias", layers[i]->bias.detach().to(torch::kFloat32));
  }
  tensors.emplace_back("obs_mean", normalizer.mean());
  tensors.emplace_back("obs_std", normalizer.stddev());
  char clip[32];
  std::snprintf(clip, sizeof(clip), "%.9g", normalizer.clip());  // 5 → "5"; floats round-trip
  const std::map<std::string, std::string> metadata = {
      {"activation", "elu"},
      {"obs_clip", clip},
      {"observation_dim", std::to_string(normalizer.mean().numel())},
      {"action_dim", std::to_string(layers.back()->weight.size(0))},
      {"num_layers", std::to_string(layers.size())}};
  safetensors::save(path, tensors, metadata);
}

}  // namespace vla::train::rl
