// AdamW (Loshchilov & Hutter): Adam with decoupled weight decay, over named parameters, with
// its state exposed by name so checkpoints save and restore it exactly. Written here rather than
// torch::optim::AdamW because that keys its state by tensor address, which a checkpoint cannot
// name; the update is the same (bias-corrected moments, decay p ← p·(1 − lr·wd)).
// Weight decay applies to tensors with ≥ 2 dimensions only: biases, norm gains and embeddings
// of one row keep their scale (the usual practice for transformers).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace vla::train {

class AdamW {
 public:
  struct Options {
    double beta1 = 0.9, beta2 = 0.999, eps = 1e-8, weight_decay = 0.01;
  };
  using Named = std::vector<std::pair<std::string, torch::Tensor>>;

  AdamW(Named params, Options options);

  // One update with learning rate `lr` from the parameters' .grad() (undefined grads skip).
  void step(double lr);
  void zero_grad();
  std::int64_t steps() const { return steps_; }
  const Named& params() const { return params_; }

  // "exp_avg/<name>", "exp_avg_sq/<name>" tensors (and the step count separately).
  Named state() const;
  // Restores state() output; throws vla::Error (kBadFile) naming a missing or mis-shaped tensor.
  void load_state(const std::map<std::string, torch::Tensor>& tensors, std::int64_t steps,
                  const std::string& source);

 private:
  Named params_;
  Options options_;
  std::vector<torch::Tensor> exp_avg_, exp_avg_sq_;
  std::int64_t steps_ = 0;
};

// Global L2 norm of the parameters' gradients; when max_norm > 0 and the norm exceeds it, the
// gradients are scaled down to max_norm. Returns the norm before clipping.
double clip_grad_norm(const AdamW::Named& params, double max_norm);

}  // namespace vla::train
