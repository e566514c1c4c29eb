// The thread count of a PPO run's tensor work. torch::set_num_threads sets libtorch's own
// intra-op pool, but the matrix products of small MLPs go to OpenBLAS, whose pool keeps its own
// count (all cores by default): on 2 cores those threads cost more in wake-ups than they gain
// on 256×128 matrices, and a product split over a different number of threads rounds
// differently, so the same seed would give other weights on another machine. Both are set.
#pragma once

namespace vla::train::rl {

// Sets both counts for its lifetime and restores the previous ones after (they are
// process-wide: the code that runs after train_ppo keeps its own settings). OpenBLAS is found
// at run time (dlsym), so a build on another BLAS still links and only torch's count is set.
class ComputeThreadsScope {
 public:
  explicit ComputeThreadsScope(int threads);
  ~ComputeThreadsScope();
  ComputeThreadsScope(const ComputeThreadsScope&) = delete;
  ComputeThreadsScope& operator=(const ComputeThreadsScope&) = delete;

 private:
  int torch_threads_ = 0;
  int blas_threads_ = 0;  // 0: no OpenBLAS loaded
};

}  // namespace vla::train::rl
