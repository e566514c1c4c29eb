// Allocations in the flow head's per-step loop, counted by replacing the global operator new in
// this test binary: every TensorImpl, storage and std container an eager op creates goes
// through it (tensor data comes from c10's CPU allocator, but never without a new TensorImpl or
// StorageImpl, so a zero count means no tensor was created).
//
// Claimed allocation-free, asserted zero: the Euler update into the preallocated action buffer
// (FlowMatchingHead::euler_update). Measured: the refill of the preallocated time buffer. Not
// allocation-free, measured and printed (RecordProperty): one action-expert forward, which runs
// eager torch ops that each create their result tensor.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "harness/fixtures.h"
#include "vla/policy/heads/flow_head.h"

namespace {
std::atomic<long> g_news{0};
}  // namespace

void* operator new(std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace vla::bench {
namespace {

TEST(HotLoopAllocations, EulerUpdateAllocatesNothing) {
  auto config = tiny_config("flow");
  auto policy = make_bench_policy(config, 5);
  auto* flow = dynamic_cast<policy::FlowMatchingHead*>(policy->model()->head.get());
  ASSERT_NE(flow, nullptr);
  torch::InferenceMode guard;
  auto ctx = policy->encode_prefix(policy->make_batch({bench_observation(config)}));
  torch::Tensor a = torch::randn({1, config.chunk_size, config.action_dim});
  torch::Tensor tau = torch::zeros({1});
  torch::Tensor v = flow->velocity(ctx, a, tau);  // warm-up: the expert's first call
  const torch::Tensor before = a.clone();

  const long n0 = g_news.load();
  policy::FlowMatchingHead::euler_update(a, v, 0.1);
  const long update_news = g_news.load() - n0;
  EXPECT_EQ(update_news, 0) << "the Euler update must reuse its buffers";
  EXPECT_TRUE(torch::allclose(a, before + 0.1 * v));  // it did update: a += 0.1 v

  const long n2 = g_news.load();
  tau.fill_(0.1);  // the time buffer's refill, measured (a dispatcher call)
  const long fill_news = g_news.load() - n2;
  RecordProperty("tau_fill_operator_new_calls", static_cast<int>(fill_news));
  EXPECT_NEAR(tau.item<double>(), 0.1, 1e-7);

  const long n1 = g_news.load();
  flow->velocity(ctx, a, tau);
  const long expert_news = g_news.load() - n1;
  RecordProperty("expert_forward_operator_new_calls", static_cast<int>(expert_news));
  std::printf(
      "[ info ] operator new calls: Euler update %ld, tau fill %ld, one expert forward %ld\n",
      update_news, fill_news, expert_news);
  EXPECT_GT(expert_news, 0);  // eager ops allocate result tensors: reported, not hidden
}

}  // namespace
}  // namespace vla::bench
