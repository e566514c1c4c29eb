// The thread count of a PPO run's tensor work. torch::set_num_threads sets libtorch's own
// intra-op pool, but the matrix products of small MLPs go to OpenBLAS, whose pool keeps its own
// count (all cores by default): on 2 cores those threads cost more in wake-ups than they gain
// on 256×128 matrices, and a product split over a different number of threads rounds
// differently, so the same seed would give other weights on another machine. Both are set.
#pragma once

namespace vla::train::rl {

// Process-wide. OpenBLAS is found at run time (dlsym), so a build on another BLAS still links.
void set_compute_threads(int threads);

}  // namespace vla::train::rl
