// launch_ranks: `vla train --nproc N` — runs N ranks of this very binary on this host, the way
// torchrun --standalone does: each child gets RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE,
// MASTER_ADDR=127.0.0.1 and a MASTER_PORT the parent found free.
#pragma once

#include <string>
#include <vector>

namespace vla::app {

// Runs `vla <args...>` as `nproc` ranks and waits for them. SIGINT / SIGTERM sent to the
// launcher go to every rank. When a rank fails (non-zero exit or a signal) the others get
// SIGTERM, then SIGKILL after 10 s, and this throws a vla::Error naming the first rank that
// failed; it returns only when every rank exited 0. A killed launcher takes its ranks with it
// (PR_SET_PDEATHSIG), so no rank outlives it holding the port.
void launch_ranks(int nproc, const std::vector<std::string>& args);

// A TCP port on 127.0.0.1 that was free a moment ago (the kernel's pick for port 0).
int pick_free_port();

}  // namespace vla::app
