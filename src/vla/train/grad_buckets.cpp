#include "vla/train/grad_buckets.h"

#include <torch/csrc/autograd/function_hook.h>
#include <torch/csrc/autograd/variable.h>

#include <exception>
#include <mutex>

#include "vla/core/error.h"
#include "vla/train/process_group.h"

namespace vla::train {

struct GradientBuckets::State {
  ProcessGroup* group = nullptr;
  std::vector<torch::Tensor> params;
  std::vector<std::vector<std::size_t>> buckets;                     // parameter indices
  std::vector<std::size_t> bucket_of;                                // per parameter
  std::vector<std::shared_ptr<torch::autograd::Node>> accumulators;  // kept alive: see ctor
  std::vector<std::uintptr_t> hook_keys;

  std::mutex mutex;
  bool armed = false;
  std::vector<std::size_t> missing;               // per bucket: parameters not yet ready
  std::size_t next = 0;                           // the next bucket to launch (strict order)
  std::size_t overlapped = 0;                     // launched by hooks in the last armed backward
  std::vector<torch::Tensor> flat;                // per launched bucket
  std::vector<std::vector<std::size_t>> members;  // the parameters each launched bucket holds
  std::vector<std::unique_ptr<ProcessGroup::Pending>> work;
  std::exception_ptr error;     // from a hook (the autograd thread); rethrown by finish()
  std::optional<double> value;  // arm()'s, until the last bucket takes it
  bool value_sent = false;      // the last launched bucket ends with it

  void reset() {
    missing.clear();
    for (const auto& b : buckets) missing.push_back(b.size());
    next = 0;
    value.reset();
    value_sent = false;
    flat.clear();
    members.clear();
    work.clear();
  }

  // Flattens bucket b's defined gradients and starts their all-reduce (caller holds mutex).
  void launch(std::size_t b) {
    std::vector<std::size_t> have;
    std::vector<torch::Tensor> grads;
    for (std::size_t i : buckets[b]) {
      const torch::Tensor& g = params[i].grad();
      if (!g.defined()) continue;
      have.push_back(i);
      grads.push_back(g.detach().reshape({-1}));
    }
    if (grads.empty()) return;
    torch::Tensor f = torch::cat(grads);
    const bool floating = f.scalar_type() == torch::kFloat || f.scalar_type() == torch::kDouble;
    if (b + 1 == buckets.size() && value && floating) {
      f = torch::cat({f, torch::full({1}, *value, f.options())});
      value_sent = true;
    }
    work.push_back(group->allreduce_sum_async(f));
    flat.push_back(std::move(f));
    members.push_back(std::move(have));
  }

  void ready(std::size_t index) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!armed || error) return;
    try {
      --missing[bucket_of[index]];
      while (next < buckets.size() && missing[next] == 0) launch(next++);
    } catch (...) {
      error = std::current_exception();
    }
  }
};

namespace {

// Runs after AccumulateGrad has added this backward's gradient into the parameter's .grad.
struct ReadyHook : torch::autograd::FunctionPostHook {
  ReadyHook(std::shared_ptr<GradientBuckets::State> s, std::size_t i)
      : state(std::move(s)), index(i) {}
  torch::autograd::variable_list operator()(
      const torch::autograd::variable_list& outputs,
      const torch::autograd::variable_list& /*inputs*/) override {
    if (auto s = state.lock()) s->ready(index);
    return outputs;
  }
  std::weak_ptr<GradientBuckets::State> state;  // the hook may outlive the buckets
  std::size_t index;
};

}  // namespace

GradientBuckets::GradientBuckets(const AdamW::Named& params, ProcessGroup& group,
                                 std::size_t bucket_bytes)
    : state_(std::make_shared<State>()) {
  State& s = *state_;
  s.group = &group;
  for (const auto& [name, p] : params) s.params.push_back(p);
  s.bucket_of.resize(s.params.size());
  std::size_t bytes = 0;
  for (std::size_t k = s.params.size(); k-- > 0;) {
    const torch::Tensor& p = s.params[k];
    const std::size_t size = static_cast<std::size_t>(p.numel()) * p.element_size();
    const bool new_dtype =
        !s.buckets.empty() && s.params[s.buckets.back().front()].scalar_type() != p.scalar_type();
    if (s.buckets.empty() || new_dtype || bytes + size > bucket_bytes) {
      s.buckets.emplace_back();
      bytes = 0;
    }
    s.buckets.back().push_back(k);
    s.bucket_of[k] = s.buckets.size() - 1;
    bytes += size;
  }
  for (std::size_t i = 0; i < s.params.size(); ++i) {
    // A parameter holds its accumulator only weakly; holding it here keeps the hook attached
    // across steps (otherwise every backward would build a fresh, hook-less one).
    auto acc = torch::autograd::impl::grad_accumulator(s.params[i]);
    if (!acc) throw_invalid_argument("GradientBuckets: a trainable tensor is not a leaf");
    s.hook_keys.push_back(acc->add_post_hook(std::make_unique<ReadyHook>(state_, i)));
    s.accumulators.push_back(std::move(acc));
  }
  s.reset();
}

GradientBuckets::~GradientBuckets() {
  State& s = *state_;
  for (std::size_t i = 0; i < s.accumulators.size(); ++i) {
    s.accumulators[i]->del_post_hook(s.hook_keys[i]);
  }
}

void GradientBuckets::arm(std::optional<double> value) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->reset();
  state_->armed = true;
  state_->value = value;
}

std::optional<double> GradientBuckets::finish() {
  State& s = *state_;
  std::lock_guard<std::mutex> lock(s.mutex);
  s.armed = false;
  if (s.error) std::rethrow_exception(std::exchange(s.error, nullptr));
  s.overlapped = s.next;
  while (s.next < s.buckets.size()) s.launch(s.next++);
  const double world = static_cast<double>(s.group->size());
  torch::NoGradGuard no_grad;
  for (std::size_t b = 0; b < s.work.size(); ++b) {
    s.work[b]->wait();
    s.flat[b].div_(world);
    std::int64_t offset = 0;
    for (std::size_t i : s.members[b]) {
      torch::Tensor g = s.params[i].mutable_grad();
      const std::int64_t n = g.numel();
      g.copy_(s.flat[b].narrow(0, offset, n).view_as(g));
      offset += n;
    }
  }
  std::optional<double> mean;
  if (s.value_sent) mean = s.flat.back()[-1].item<double>();
  s.reset();
  return mean;
}

std::size_t GradientBuckets::launched_during_backward() const {
  return state_->overlapped;
}

std::size_t GradientBuckets::bucket_count() const {
  return state_->buckets.size();
}

}  // namespace vla::train
