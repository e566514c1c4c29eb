#include "vla/nn/training_memory.h"

#include <mutex>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace vla::nn {

void retain_training_memory() {
  static std::once_flag once;
  std::call_once(once, [] {
#if defined(__GLIBC__)
    // Blocks below 32 MiB (glibc's largest mmap threshold) come from the heap, a freed heap top
    // is kept up to 1 GiB, and the heap grows in 64 MiB steps.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 64 << 20);
#endif
  });
}

}  // namespace vla::nn
