#include "vla/core/rng.h"

#include <atomic>

namespace vla {
namespace {
std::atomic<TorchSeedHook> g_torch_seed_hook{nullptr};
}  // namespace

std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) {
  // SplitMix64 finalizer over (seed, stream): nearby inputs give unrelated outputs.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

void set_torch_seed_hook(TorchSeedHook hook) {
  g_torch_seed_hook.store(hook);
}

Rng seed_everything(std::uint64_t seed) {
  if (auto hook = g_torch_seed_hook.load()) hook(mix_seed(seed, 0));
  return Rng(mix_seed(seed, 1));
}

}  // namespace vla
