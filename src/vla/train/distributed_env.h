// DistributedEnv: where this process sits in a data-parallel run, read from the environment
// variables torchrun sets (RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT), so that
// `vla train` runs under torchrun, under `vla train --nproc N` or from a hand-written launch
// script alike (docs/distributed.md). Torch-free: the app reads it before anything heavy.
#pragma once

#include <chrono>
#include <string>

namespace vla::train {

struct DistributedEnv {
  int rank = 0;
  int world_size = 1;
  int local_rank = 0;
  std::string master_addr;  // the host running rank 0 (its TCPStore)
  int master_port = 0;
  // How long one collective (all-reduce, broadcast) may wait for the other ranks before the run
  // fails; a rank that dies closes its sockets and fails the others at once, this bounds a hang.
  std::chrono::milliseconds timeout = std::chrono::seconds(30);
  // VLA_DIST_DELAY_MS, a test / what-if tool: a simulated one-way network latency that every
  // collective of this rank waits (process_group.h; docs/distributed.md "Simulating a slow
  // network"). Zero when unset.
  std::chrono::nanoseconds collective_delay{0};

  bool distributed() const { return world_size > 1; }
};

// Reads the variables; WORLD_SIZE unset (or 1) is a single-process run. A malformed or
// inconsistent value throws vla::Error (kBadConfig) naming the variable (VLA_DIST_DELAY_MS too:
// a finite number of milliseconds >= 0, checked even in a single-process run, where it does
// nothing).
DistributedEnv read_distributed_env();

}  // namespace vla::train
