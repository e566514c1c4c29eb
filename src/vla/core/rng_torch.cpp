#include "vla/core/rng_torch.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <cmath>

#include "vla/core/rng.h"

namespace vla {
namespace {

thread_local c10::optional<at::Generator> t_scoped;

// U(±1/sqrt(fan_in)) for weight and bias: kaiming_uniform_(a = sqrt(5)) and the bias rule of
// torch's Linear / ConvNd reset_parameters().
void redraw(torch::Tensor& weight, torch::Tensor& bias, const at::Generator& generator) {
  const std::int64_t fan_in = weight.numel() / weight.size(0);
  const double bound = fan_in > 0 ? 1.0 / std::sqrt(static_cast<double>(fan_in)) : 0.0;
  weight.uniform_(-bound, bound, generator);
  if (bias.defined()) bias.uniform_(-bound, bound, generator);
}

}  // namespace

void install_torch_seeding() {
  set_torch_seed_hook([](std::uint64_t seed) { torch::manual_seed(seed); });
}

at::Generator make_torch_generator(std::uint64_t seed) {
  return at::detail::createCPUGenerator(seed);
}

TorchGeneratorScope::TorchGeneratorScope(c10::optional<at::Generator> generator)
    : outer_(t_scoped) {
  t_scoped = std::move(generator);
}

TorchGeneratorScope::~TorchGeneratorScope() {
  t_scoped = std::move(outer_);
}

c10::optional<at::Generator> scoped_torch_generator() {
  return t_scoped;
}

void redraw_torch_default_init(torch::nn::Module& root, at::Generator generator) {
  torch::NoGradGuard no_grad;
  for (const auto& m : root.modules(/*include_self=*/true)) {
    if (auto* l = m->as<torch::nn::Linear>()) {
      redraw(l->weight, l->bias, generator);
    } else if (auto* c1 = m->as<torch::nn::Conv1d>()) {
      redraw(c1->weight, c1->bias, generator);
    } else if (auto* c2 = m->as<torch::nn::Conv2d>()) {
      redraw(c2->weight, c2->bias, generator);
    } else if (auto* c3 = m->as<torch::nn::Conv3d>()) {
      redraw(c3->weight, c3->bias, generator);
    }
  }
}

}  // namespace vla
