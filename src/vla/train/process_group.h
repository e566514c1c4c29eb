// ProcessGroup: this rank's membership of a data-parallel run, on libtorch's own c10d: a TCPStore
// rendezvous at MASTER_ADDR:MASTER_PORT (rank 0 serves it) and a ProcessGroupGloo over TCP. The
// c10d and Gloo headers stay in process_group.cpp; this header only needs tensors.
//
// Every collective blocks until all ranks take part (or its async handle is waited on) and is
// called by every rank in the same order. A peer that dies closes its sockets, so the others
// fail at their next collective; a silent one fails them after DistributedEnv::timeout. Either
// way the error is a vla::Error (kIo) that names the collective and the rank.
//
// DistributedEnv::collective_delay (VLA_DIST_DELAY_MS, a test / what-if tool: docs/distributed.md
// "Simulating a slow network"): a one-way network latency injected into every collective of this
// rank — each completes no earlier than that long after this rank issued it. Gloo still starts
// it at once (its own timeout is unaffected), so an asynchronous all-reduce's latency overlaps
// whatever the rank does before waiting for it, as a real link's would.
#pragma once

#include <torch/torch.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "vla/train/distributed_env.h"

namespace vla::train {

class ProcessGroup {
 public:
  // An asynchronous all-reduce in flight (GradientBuckets overlaps them with backward).
  class Pending {
   public:
    virtual ~Pending() = default;
    virtual void wait() = 0;  // throws like the blocking collectives
  };

  // Joins the rendezvous (waits up to 5 minutes for every rank to arrive) and the Gloo group.
  static std::shared_ptr<ProcessGroup> join(const DistributedEnv& env);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const;
  int size() const;

  void allreduce_sum(std::vector<torch::Tensor>& tensors);  // in place, every rank gets the sum
  std::unique_ptr<Pending> allreduce_sum_async(torch::Tensor& flat);
  double mean(double value);  // the mean of `value` over the ranks
  void broadcast(std::vector<torch::Tensor>& tensors, int root);  // in place
  // Every rank's `t` (same shape and dtype on every rank), in rank order.
  std::vector<torch::Tensor> allgather(const torch::Tensor& t);
  void barrier();

  // How long this rank has been blocked in collectives since join(): the blocking ones whole,
  // the asynchronous ones inside Pending::wait() (the injected delay included).
  std::chrono::nanoseconds waited() const;
  std::chrono::nanoseconds injected_delay() const;  // VLA_DIST_DELAY_MS
  // Collectives this rank has started since join() (each pays one network latency).
  std::int64_t collectives() const;

  struct Impl;  // the c10d objects (process_group.cpp)

 private:
  explicit ProcessGroup(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vla::train
