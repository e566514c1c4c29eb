#include "vla/core/rng_torch.h"

#include <torch/torch.h>

#include "vla/core/rng.h"

namespace vla {

void install_torch_seeding() {
  set_torch_seed_hook([](std::uint64_t seed) { torch::manual_seed(seed); });
}

}  // namespace vla
