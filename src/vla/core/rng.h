// Seeding: every random choice in libvla draws from an Rng built from one uint64_t seed.
// seed_everything() also seeds libtorch's global generator (through a hook set by
// vla_core_torch), so one number reproduces a whole run byte for byte.
#pragma once

#include <cstdint>
#include <random>

namespace vla {

// SplitMix64: derives well-mixed child seeds (per episode, per worker, per stream) from a parent.
std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream);

// The project RNG: a 64-bit Mersenne Twister with explicit seeding and small helpers.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : engine_(seed) {}

  double uniform(double lo = 0.0, double hi = 1.0) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  double normal(double mean = 0.0, double stddev = 1.0) {
    return std::normal_distribution<double>(mean, stddev)(engine_);
  }
  // Integer in [lo, hi] inclusive.
  std::int64_t uniform_int(std::int64_t lo, std::int64_t hi) {
    return std::uniform_int_distribution<std::int64_t>(lo, hi)(engine_);
  }
  bool bernoulli(double p) { return uniform() < p; }
  std::uint64_t next_u64() { return engine_(); }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

// Seeds libtorch (CPU generator) and returns an Rng for the project's own draws.
Rng seed_everything(std::uint64_t seed);

// Set by vla_core_torch at static-init-free registration (see rng_torch.cpp): core itself never
// links torch, so it calls through this pointer when torch is present.
using TorchSeedHook = void (*)(std::uint64_t);
void set_torch_seed_hook(TorchSeedHook hook);

}  // namespace vla
