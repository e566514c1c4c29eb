#include "vla/nn/linear.h"

#include <cmath>
#include <string>

#include "vla/core/error.h"
#include "vla/core/rng_torch.h"

namespace vla::nn {

LinearImpl::LinearImpl(std::int64_t in_features, std::int64_t out_features, bool with_bias)
    : in_(in_features), out_(out_features) {
  if (in_features <= 0 || out_features <= 0) {
    throw_invalid_argument("Linear: features must be positive, got in=" +
                           std::to_string(in_features) + " out=" + std::to_string(out_features));
  }
  // PyTorch's nn.Linear initialisation: U(-1/sqrt(in), 1/sqrt(in)) for weight and bias, from
  // the caller's TorchGeneratorScope if any (vla/core/rng_torch.h).
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_features));
  const auto gen = scoped_torch_generator();
  weight = register_parameter(
      "weight", torch::empty({out_features, in_features}).uniform_(-bound, bound, gen));
  if (with_bias)
    bias = register_parameter("bias", torch::empty({out_features}).uniform_(-bound, bound, gen));
}

void LinearImpl::add_adapter(const AdapterOptions& options) {
  if (has_adapter()) throw_invalid_argument("Linear: an adapter is already attached");
  if (options.rank <= 0)
    throw_invalid_argument("LoRA rank must be positive, got " + std::to_string(options.rank));
  if (options.num_experts <= 0) throw_invalid_argument("MoE-LoRA num_experts must be positive");
  if (options.dropout < 0.0 || options.dropout >= 1.0) {
    throw_invalid_argument("LoRA dropout must be in [0, 1), got " +
                           std::to_string(options.dropout));
  }
  adapter_ = options;
  const std::int64_t r = options.rank;
  const std::int64_t e = options.num_experts;
  // PEFT's default: A ~ kaiming_uniform(a = sqrt(5)) = U(-1/sqrt(in), 1/sqrt(in)); B = 0.
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_));
  torch::NoGradGuard no_grad;
  const auto gen = scoped_torch_generator();  // apply_lora's seed (lora.cpp)
  if (e == 1) {
    lora_A_ = register_parameter("lora_A", torch::empty({r, in_}).uniform_(-bound, bound, gen));
    lora_B_ = register_parameter("lora_B", torch::zeros({out_, r}));
  } else {
    lora_A_ = register_parameter("lora_A", torch::empty({e, r, in_}).uniform_(-bound, bound, gen));
    lora_B_ = register_parameter("lora_B", torch::zeros({e, out_, r}));
    scale_head_ = register_module("lora_scale_head", torch::nn::Linear(in_, e));
    if (gen) redraw_torch_default_init(*scale_head_, *gen);
  }
}

void LinearImpl::add_language_adapter(const AdapterOptions& options) {
  if (!has_adapter() || is_moe()) {
    throw_invalid_argument("Linear: a language adapter goes beside a plain LoRA adapter");
  }
  if (is_gated()) throw_invalid_argument("Linear: a language adapter is already attached");
  if (merged_) throw_invalid_argument("Linear: unmerge the action adapter first");
  if (options.rank <= 0 || options.num_experts != 1 || options.dropout < 0.0 ||
      options.dropout >= 1.0) {
    throw_invalid_argument(
        "Linear: a language adapter needs rank > 0, one expert, dropout in [0, 1)");
  }
  language_ = options;
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_));
  torch::NoGradGuard no_grad;
  const auto gen = scoped_torch_generator();
  lang_A_ = register_parameter("lora_lang_A",
                               torch::empty({options.rank, in_}).uniform_(-bound, bound, gen));
  lang_B_ = register_parameter("lora_lang_B", torch::zeros({out_, options.rank}));
  gate_ = register_module("lora_gate", torch::nn::Linear(in_, 2));
  gate_->weight.zero_();
  gate_->bias.zero_();
}

torch::Tensor LinearImpl::gates(const torch::Tensor& x) {
  if (is_gated()) return 2.0 * torch::sigmoid(gate_->forward(x));
  if (!is_moe()) throw_invalid_argument("Linear::gates: layer has no MoE-LoRA adapter");
  return torch::softmax(scale_head_->forward(x), -1);
}

torch::Tensor LinearImpl::delta_weight() const {
  const double scale = adapter_.alpha / static_cast<double>(adapter_.rank);
  return torch::matmul(lora_B_, lora_A_) * scale;
}

void LinearImpl::merge() {
  if (!has_adapter()) throw_invalid_argument("Linear::merge: no adapter to merge");
  if (is_moe() || is_gated()) {
    throw_invalid_argument("Linear::merge: the adapters' gates depend on the input; cannot merge");
  }
  if (merged_) return;
  torch::NoGradGuard no_grad;
  weight.add_(delta_weight());
  merged_ = true;
}

void LinearImpl::unmerge() {
  if (!merged_) return;
  torch::NoGradGuard no_grad;
  weight.sub_(delta_weight());
  merged_ = false;
}

torch::Tensor LinearImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::nn::functional::linear(x, weight, bias);
  if (!has_adapter() || merged_) return y;
  torch::Tensor xa = x;
  if (adapter_.dropout > 0.0 && is_training()) {
    // torch::dropout's mask, drawn from the caller's TorchGeneratorScope (the trainer's run
    // generator; torch::dropout takes none).
    const double keep = 1.0 - adapter_.dropout;
    xa = x * torch::empty_like(x).bernoulli_(keep, scoped_torch_generator()).div_(keep);
  }
  const double scale = adapter_.alpha / static_cast<double>(adapter_.rank);
  if (is_gated()) {
    const torch::Tensor lam = gates(x);  // [..., 2]
    const double lang_scale = language_.alpha / static_cast<double>(language_.rank);
    torch::Tensor xl = x;
    if (language_.dropout > 0.0 && is_training()) {
      const double keep = 1.0 - language_.dropout;
      xl = x * torch::empty_like(x).bernoulli_(keep, scoped_torch_generator()).div_(keep);
    }
    const torch::Tensor action = torch::matmul(torch::matmul(xa, lora_A_.t()), lora_B_.t());
    const torch::Tensor language = torch::matmul(torch::matmul(xl, lang_A_.t()), lang_B_.t());
    return y + action * (lam.narrow(-1, 0, 1) * scale) +
           language * (lam.narrow(-1, 1, 1) * lang_scale);
  }
  if (!is_moe()) {
    // Two thin matmuls (x Aᵀ) Bᵀ instead of forming B A: r is much smaller than in/out.
    return y + torch::matmul(torch::matmul(xa, lora_A_.t()), lora_B_.t()) * scale;
  }
  // MoE: all experts' A stacked into one [E·r, in] matmul, gated per token, then one [out, E·r].
  const std::int64_t e = adapter_.num_experts;
  const std::int64_t r = adapter_.rank;
  torch::Tensor z = torch::matmul(xa, lora_A_.reshape({e * r, in_}).t());  // [..., E·r]
  auto lead = z.sizes().vec();
  lead.pop_back();
  auto zs = lead;
  zs.push_back(e);
  zs.push_back(r);
  torch::Tensor lam = gates(x).unsqueeze(-1);  // [..., E, 1]
  z = (z.reshape(zs) * lam).reshape(z.sizes());
  torch::Tensor b_cat = lora_B_.permute({1, 0, 2}).reshape({out_, e * r});  // [out, E·r]
  return y + torch::matmul(z, b_cat.t()) * scale;
}

}  // namespace vla::nn
