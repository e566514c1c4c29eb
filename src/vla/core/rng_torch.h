// Connects seed_everything() to libtorch. Call install_torch_seeding() once at start-up in any
// program that uses torch (the vla binary, torch test suites); core itself never links torch.
#pragma once

namespace vla {
void install_torch_seeding();
}  // namespace vla
