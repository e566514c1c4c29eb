#include "vla/train/adamw.h"

#include <cmath>

#include "vla/core/error.h"

namespace vla::train {

AdamW::AdamW(Named params, Options options) : params_(std::move(params)), options_(options) {
  for (const auto& [name, p] : params_) {
    exp_avg_.push_back(torch::zeros_like(p));
    exp_avg_sq_.push_back(torch::zeros_like(p));
  }
}

void AdamW::zero_grad() {
  for (auto& [name, p] : params_) {
    if (p.grad().defined()) {
      p.mutable_grad().detach_();
      p.mutable_grad().zero_();
    }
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
    if (options_.weight_decay > 0 && p.dim() >= 2) p.mul_(1.0 - lr * options_.weight_decay);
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
    if (p.grad().defined()) sq += p.grad().pow(2).sum().item<double>();
  }
  const double norm = std::sqrt(sq);
  if (max_norm > 0 && norm > max_norm) {
    const double scale = max_norm / (norm + 1e-6);
    for (const auto& [name, p] : params) {
      if (p.grad().defined()) p.grad().mul_(scale);
    }
  }
  return norm;
}

}  // namespace vla::train
