// GradientBuckets: averages a stage's trainable gradients over the ranks of a ProcessGroup, in
// buckets of at most `bucket_bytes` (flattened, PyTorch DDP's 25 MB default), overlapped with
// backward the way DDP's Reducer does it (c10d's reducer.hpp is not usable from Debian's headers:
// it includes torch/csrc/distributed/autograd, which the package does not ship).
//
// A post hook on each parameter's gradient accumulator marks it ready; when every parameter of a
// bucket is ready its gradients are flattened and an asynchronous Gloo all-reduce is launched
// while backward goes on with earlier layers. Buckets hold the parameters in reverse model order
// (roughly the order backward produces them) and are launched strictly in bucket order, so every
// rank issues the same collectives in the same sequence. finish() launches what backward left
// (buckets holding parameters no loss reached), waits, divides by the world size and copies the
// means back into the .grad tensors. Parameters without a gradient stay without one: every rank
// runs the same graph (same model, same data source per global batch), so the set is the same.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "vla/train/adamw.h"

namespace vla::train {

class ProcessGroup;

class GradientBuckets {
 public:
  GradientBuckets(const AdamW::Named& params, ProcessGroup& group,
                  std::size_t bucket_bytes = std::size_t{25} << 20);
  ~GradientBuckets();  // removes its hooks
  GradientBuckets(const GradientBuckets&) = delete;
  GradientBuckets& operator=(const GradientBuckets&) = delete;

  // The next backward is the last micro-batch of a step: reduce while it runs. Without arm(),
  // backward only accumulates (the grad_accum micro-batches before the last). `value` (the
  // step's loss) rides along as one more element of the last bucket, so averaging it over the
  // ranks costs no collective — and no network latency — of its own.
  void arm(std::optional<double> value = std::nullopt);
  // After the armed backward: every gradient is the mean over the ranks. Returns the mean of
  // the armed `value` when it rode along; nullopt when there was none, or the last bucket could
  // not carry it (no gradient in it, or not a float32/float64 bucket): average it yourself.
  std::optional<double> finish();
  std::size_t bucket_count() const;
  // Of the last finish()'s buckets, how many the hooks launched while backward still ran.
  std::size_t launched_during_backward() const;

  struct State;  // shared with the hooks (grad_buckets.cpp)

 private:
  std::shared_ptr<State> state_;
};

}  // namespace vla::train
