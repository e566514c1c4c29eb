#include "vla/train/rl/compute_threads.h"

#include <dlfcn.h>
#include <torch/torch.h>

namespace vla::train::rl {
namespace {

using SetBlasThreads = void (*)(int);
using GetBlasThreads = int (*)();

SetBlasThreads openblas_setter() {
  return reinterpret_cast<SetBlasThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
}

}  // namespace

ComputeThreadsScope::ComputeThreadsScope(int threads) : torch_threads_(torch::get_num_threads()) {
  torch::set_num_threads(threads);
  const auto get =
      reinterpret_cast<GetBlasThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  const SetBlasThreads set = openblas_setter();
  if (get && set) {
    blas_threads_ = get();
    set(threads);
  }
}

ComputeThreadsScope::~ComputeThreadsScope() {
  torch::set_num_threads(torch_threads_);
  if (blas_threads_ > 0) openblas_setter()(blas_threads_);
}

}  // namespace vla::train::rl
