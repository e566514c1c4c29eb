// libtorch randomness: install_torch_seeding() connects seed_everything() to libtorch's global
// generator (call it once at start-up in any program that uses torch; core itself never links
// torch). Code that must be reproducible whatever else the process draws uses a generator of its
// own instead: make_torch_generator(seed), passed to the op (torch::randn(sizes, gen, …)), or,
// where an op sits deep in modules that take no generator argument (weight initialisation, LoRA
// dropout), a TorchGeneratorScope that scoped_torch_generator() reads on the same thread.
#pragma once

#include <ATen/core/Generator.h>
#include <c10/util/Optional.h>
#include <torch/nn/module.h>

#include <cstdint>

namespace vla {

void install_torch_seeding();

// A CPU generator of its own (libtorch's default generator is neither read nor changed).
at::Generator make_torch_generator(std::uint64_t seed);

// While alive, scoped_torch_generator() on this thread returns `generator`; scopes nest (the
// destructor restores the outer one). Other threads are not affected.
class TorchGeneratorScope {
 public:
  explicit TorchGeneratorScope(c10::optional<at::Generator> generator);
  ~TorchGeneratorScope();
  TorchGeneratorScope(const TorchGeneratorScope&) = delete;
  TorchGeneratorScope& operator=(const TorchGeneratorScope&) = delete;

 private:
  c10::optional<at::Generator> outer_;
};

// The innermost scope's generator on this thread; nullopt outside any scope (ops then use
// libtorch's default generator, as they would without one).
c10::optional<at::Generator> scoped_torch_generator();

// Redraws the weight and bias of every torch::nn::Conv1d/2d/3d and torch::nn::Linear under `root`
// as their reset_parameters() does (U(±1/sqrt(fan_in))), from `generator`: those modules
// initialise from libtorch's default generator when constructed and take no generator.
void redraw_torch_default_init(torch::nn::Module& root, at::Generator generator);

}  // namespace vla
