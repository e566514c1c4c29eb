#include "vla/train/adamw.h"

#include <cmath>

#include "vla/core/error.h"
#include "vla/train/optim_kernels.h"

namespace vla::train {

AdamW::AdamW(Named params, Options options) : params_(std::move(params)), options_(options) {
  for (const auto& [name, p] : params_) {
    exp_avg_.push_back(torch::zeros_like(p));
    exp_avg_sq_.push_back(torch::zeros_like(p));
  }
}

namespace {
// Whether optim_kernels.h may run on these tensors (float CPU contiguous, same size).
bool flat_float(std::initializer_list<const torch::Tensor*> ts) {
  const std::int64_t n = (*ts.begin())->numel();
  for (const torch::Tensor* t : ts) {
    if (!t->defined() || t->scalar_type() != torch::kFloat || !t->device().is_cpu() ||
        !t->is_contiguous() || t->numel() != n) {
      return false;
    }
  }
  return true;
}
}  // namespace

void AdamW::zero_grad() {
  // set_to_none: the next backward hands its gradient over instead of adding it to zeros.
  for (auto& [name, p] : params_) {
    if (p.grad().defined()) p.mutable_grad().reset();
  }
}

void AdamW::step(double lr) {
  torch::NoGradGuard no_grad;
  ++steps_;
  const double bc1 = 1.0 - std::pow(options_.beta1, static_cast<double>(steps_));
  const double bc2 = 1.0 - std::pow(options_.beta2, static_cast<double>(steps_));
  for (std::size_t i = 0; i < params_.size(); ++i) {
    torch::Tensor& p = params_[i].second;
    if (!p.grad().defined()) continue;
    const torch::Tensor& g = p.grad();
    const bool decay = options_.weight_decay > 0 && p.dim() >= 2;
    if (flat_float({&p, &g, &exp_avg_[i], &exp_avg_sq_[i]})) {
      AdamWStep s;
      s.lr = static_cast<float>(lr);
      s.beta1 = static_cast<float>(options_.beta1);
      s.beta2 = static_cast<float>(options_.beta2);
      s.one_minus_beta1 = static_cast<float>(1.0 - options_.beta1);
      s.one_minus_beta2 = static_cast<float>(1.0 - options_.beta2);
      s.eps = static_cast<float>(options_.eps);
      s.decay = decay ? static_cast<float>(1.0 - lr * options_.weight_decay) : 1.0f;
      s.inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(bc2));
      s.step_size = static_cast<float>(lr / bc1);
      adamw_update(p.data_ptr<float>(), g.data_ptr<float>(), exp_avg_[i].data_ptr<float>(),
                   exp_avg_sq_[i].data_ptr<float>(), p.numel(), s);
      // A raw-pointer write leaves the version counter alone; caches keyed on it (the inference
      // kernels' packed weights, nn/packed_weights.h) must see the change.
      p.unsafeGetTensorImpl()->bump_version();
      continue;
    }
    if (decay) p.mul_(1.0 - lr * options_.weight_decay);
    exp_avg_[i].mul_(options_.beta1).add_(g, 1.0 - options_.beta1);
    exp_avg_sq_[i].mul_(options_.beta2).addcmul_(g, g, 1.0 - options_.beta2);
    torch::Tensor denom = (exp_avg_sq_[i].sqrt() / std::sqrt(bc2)).add_(options_.eps);
    p.addcdiv_(exp_avg_[i], denom, -lr / bc1);
  }
}

AdamW::Named AdamW::state() const {
  Named out;
  for (std::size_t i = 0; i < params_.size(); ++i) {
    out.emplace_back("exp_avg/" + params_[i].first, exp_avg_[i]);
    out.emplace_back("exp_avg_sq/" + params_[i].first, exp_avg_sq_[i]);
  }
  return out;
}

void AdamW::load_state(const std::map<std::string, torch::Tensor>& tensors, std::int64_t steps,
                       const std::string& source) {
  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const std::pair<const char*, torch::Tensor*> slots[] = {{"exp_avg/", &exp_avg_[i]},
                                                            {"exp_avg_sq/", &exp_avg_sq_[i]}};
    for (const auto& [prefix, dst] : slots) {
      const std::string key = prefix + params_[i].first;
      auto it = tensors.find(key);
      if (it == tensors.end())
        throw_bad_file(source + ": optimizer state '" + key + "' is missing");
      if (it->second.sizes() != dst->sizes()) {
        throw_bad_file(source + ": optimizer state '" + key + "' has shape " +
                       c10::str(it->second.sizes()) + ", the parameter is " +
                       c10::str(dst->sizes()));
      }
      dst->copy_(it->second);
    }
  }
  steps_ = steps;
}

double clip_grad_norm(const AdamW::Named& params, double max_norm) {
  torch::NoGradGuard no_grad;
  double sq = 0;
  for (const auto& [name, p] : params) {
    const torch::Tensor& g = p.grad();
    if (!g.defined()) continue;
    sq += flat_float({&g}) ? sum_squares(g.data_ptr<float>(), g.numel())
                           : g.pow(2).sum().item<double>();
  }
  const double norm = std::sqrt(sq);
  if (max_norm > 0 && norm > max_norm) {
    const double scale = max_norm / (norm + 1e-6);
    for (const auto& [name, p] : params) {
      torch::Tensor g = p.grad();
      if (!g.defined()) continue;
      if (flat_float({&g})) {
        scale_values(g.data_ptr<float>(), g.numel(), static_cast<float>(scale));
      } else {
        g.mul_(scale);
      }
    }
  }
  return norm;
}

}  // namespace vla::train
