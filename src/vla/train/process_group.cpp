#include "vla/train/process_group.h"

#include <atomic>
#include <cstdlib>
#include <thread>

#include "vla/core/error.h"
#include "vla/core/log.h"

// libtorch builds c10d's Gloo backend only under this macro; Debian's libtorch_cpu exports its
// symbols, the Gloo headers come from libgloo-dev. Defined here (after the torch PCH) rather than
// on the command line, where it would invalidate the shared precompiled header.
#if __has_include(<gloo/algorithm.h>)
#define USE_C10D_GLOO 1
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#define VLA_HAVE_GLOO 1
#endif

namespace vla::train {

#ifdef VLA_HAVE_GLOO
namespace {

using Clock = std::chrono::steady_clock;

bool is_loopback(const std::string& host) {
  return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1";
}

std::string gloo_message(const std::exception& e) {
  if (const auto* c = dynamic_cast<const c10::Error*>(&e)) return c->what_without_backtrace();
  return e.what();
}

}  // namespace

struct ProcessGroup::Impl {
  DistributedEnv env;
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  std::atomic<std::int64_t> waited_ns{0};  // blocked in collectives (ProcessGroup::waited)
  std::atomic<std::int64_t> issued{0};     // collectives started (ProcessGroup::collectives)

  // Runs one collective; Gloo's errors become one message a user can act on.
  template <class F>
  auto guarded(const std::string& what, F&& f) -> decltype(f()) {
    try {
      return f();
    } catch (const std::exception& e) {
      throw_io("distributed " + what + " failed on rank " + std::to_string(env.rank) + " of " +
               std::to_string(env.world_size) +
               ": another rank died, was stopped or became unreachable, or took longer than "
               "the collective timeout (" +
               std::to_string(env.timeout.count() / 1000) + " s, --dist-timeout) [" +
               gloo_message(e) + "]");
    }
  }

  // Waits for `work`, issued at `issued`, and not before issued + env.collective_delay (the
  // simulated latency); the time from `from` on counts as blocked.
  void complete(const std::string& what, c10d::Work& work, Clock::time_point issued,
                Clock::time_point from) {
    std::this_thread::sleep_until(issued + env.collective_delay);
    guarded(what, [&] { return work.wait(); });
    waited_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - from).count();
  }

  // A blocking collective: `issue` returns its Work, which is waited for at once.
  template <class F>
  void blocking(const std::string& what, F&& issue) {
    const Clock::time_point t = Clock::now();
    ++issued;
    const c10::intrusive_ptr<c10d::Work> work = guarded(what, issue);
    complete(what, *work, t, t);
  }
};

namespace {

class GlooPending : public ProcessGroup::Pending {
 public:
  GlooPending(c10::intrusive_ptr<c10d::Work> work, ProcessGroup::Impl& impl,
              Clock::time_point issued)
      : work_(std::move(work)), impl_(impl), issued_(issued) {}
  void wait() override { impl_.complete("gradient all-reduce", *work_, issued_, Clock::now()); }

 private:
  c10::intrusive_ptr<c10d::Work> work_;
  ProcessGroup::Impl& impl_;
  Clock::time_point issued_;
};

std::shared_ptr<::gloo::transport::Device> gloo_device(const DistributedEnv& env) {
  // GLOO_SOCKET_IFNAME picks the interface as in PyTorch; a loopback master means one host.
  if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname) {
    return c10d::ProcessGroupGloo::createDeviceForInterface(ifname);
  }
  if (is_loopback(env.master_addr)) {
    return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  }
  return c10d::ProcessGroupGloo::createDefaultDevice();  // this host's name, resolved
}

}  // namespace

std::shared_ptr<ProcessGroup> ProcessGroup::join(const DistributedEnv& env) {
  auto impl = std::make_unique<Impl>();
  impl->env = env;
  const std::string where = env.master_addr + ":" + std::to_string(env.master_port);
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<std::uint16_t>(env.master_port);
    so.isServer = env.rank == 0;
    so.numWorkers = env.world_size;
    so.waitWorkers = true;
    // Ranks of a multi-host launch start minutes apart; the collectives get env.timeout.
    so.timeout = std::max<std::chrono::milliseconds>(env.timeout, std::chrono::minutes(5));
    impl->store = c10::make_intrusive<c10d::TCPStore>(env.master_addr, so);
  } catch (const std::exception& e) {
    throw_io("distributed rendezvous at MASTER_ADDR:MASTER_PORT=" + where + " failed on rank " +
             std::to_string(env.rank) + " (" + gloo_message(e) + ")");
  }
  try {
    auto opts = c10d::ProcessGroupGloo::Options::create();
    opts->timeout = env.timeout;
    opts->devices.push_back(gloo_device(env));
    impl->group =
        c10::make_intrusive<c10d::ProcessGroupGloo>(impl->store, env.rank, env.world_size, opts);
  } catch (const std::exception& e) {
    throw_io("distributed: rank " + std::to_string(env.rank) +
             " could not connect its Gloo group (store " + where + "): " + gloo_message(e));
  }
  if (env.rank == 0 && impl->env.collective_delay.count() > 0) {
    log::info(
        "data parallel: VLA_DIST_DELAY_MS={:g}: every collective completes no earlier than "
        "that many ms after it is issued (a simulated network latency)",
        std::chrono::duration<double, std::milli>(env.collective_delay).count());
  }
  return std::shared_ptr<ProcessGroup>(new ProcessGroup(std::move(impl)));
}

int ProcessGroup::rank() const {
  return impl_->env.rank;
}
int ProcessGroup::size() const {
  return impl_->env.world_size;
}

std::chrono::nanoseconds ProcessGroup::waited() const {
  return std::chrono::nanoseconds(impl_->waited_ns.load());
}

std::int64_t ProcessGroup::collectives() const {
  return impl_->issued.load();
}
std::chrono::nanoseconds ProcessGroup::injected_delay() const {
  return impl_->env.collective_delay;
}

void ProcessGroup::allreduce_sum(std::vector<torch::Tensor>& tensors) {
  impl_->blocking("all-reduce", [&] { return impl_->group->allreduce(tensors); });
}

std::unique_ptr<ProcessGroup::Pending> ProcessGroup::allreduce_sum_async(torch::Tensor& flat) {
  std::vector<torch::Tensor> one{flat};
  const Clock::time_point issued = Clock::now();
  ++impl_->issued;
  auto work = impl_->guarded("gradient all-reduce", [&] { return impl_->group->allreduce(one); });
  return std::make_unique<GlooPending>(std::move(work), *impl_, issued);
}

double ProcessGroup::mean(double value) {
  std::vector<torch::Tensor> t{torch::tensor({value}, torch::kFloat64)};
  allreduce_sum(t);
  return t[0].item<double>() / static_cast<double>(size());
}

void ProcessGroup::broadcast(std::vector<torch::Tensor>& tensors, int root) {
  c10d::BroadcastOptions o;
  o.rootRank = root;
  impl_->blocking("broadcast", [&] { return impl_->group->broadcast(tensors, o); });
}

std::vector<torch::Tensor> ProcessGroup::allgather(const torch::Tensor& t) {
  std::vector<torch::Tensor> in{t.contiguous()};
  std::vector<std::vector<torch::Tensor>> out(1);
  for (int r = 0; r < size(); ++r) out[0].push_back(torch::empty_like(in[0]));
  impl_->blocking("all-gather", [&] { return impl_->group->allgather(out, in); });
  return out[0];
}

void ProcessGroup::barrier() {
  impl_->blocking("barrier", [&] { return impl_->group->barrier(); });
}

#else  // built without the Gloo headers

struct ProcessGroup::Impl {};

std::shared_ptr<ProcessGroup> ProcessGroup::join(const DistributedEnv&) {
  throw Error(ErrorCategory::kUnsupported,
              "distributed training: this build has no Gloo headers (install libgloo-dev and "
              "rebuild)");
}
int ProcessGroup::rank() const {
  return 0;
}
int ProcessGroup::size() const {
  return 1;
}
void ProcessGroup::allreduce_sum(std::vector<torch::Tensor>&) {}
std::unique_ptr<ProcessGroup::Pending> ProcessGroup::allreduce_sum_async(torch::Tensor&) {
  return nullptr;
}
double ProcessGroup::mean(double value) {
  return value;
}
void ProcessGroup::broadcast(std::vector<torch::Tensor>&, int) {}
std::vector<torch::Tensor> ProcessGroup::allgather(const torch::Tensor& t) {
  return {t};
}
void ProcessGroup::barrier() {}
std::chrono::nanoseconds ProcessGroup::waited() const {
  return std::chrono::nanoseconds(0);
}
std::int64_t ProcessGroup::collectives() const {
  return 0;
}
std::chrono::nanoseconds ProcessGroup::injected_delay() const {
  return std::chrono::nanoseconds(0);
}

#endif

ProcessGroup::ProcessGroup(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ProcessGroup::~ProcessGroup() = default;

}  // namespace vla::train
