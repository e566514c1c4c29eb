// Allocations in the flow head's per-step loop, counted by replacing the global operator new in
// this test binary: every TensorImpl, storage and std container an eager op creates goes
// through it (tensor data comes from c10's CPU allocator, but never without a new TensorImpl or
// StorageImpl, so a zero count means no tensor was created).
//
// Asserted zero: the Euler update into the preallocated action buffer
// (FlowMatchingHead::euler_update), and one whole denoising step after the chunk's first
// (FlowMatchingHead::step: the time-buffer refill, the action-expert forward on its inference
// kernel with the chunk's Prepared workspace, and the update). The first step of a chunk may
// allocate (the workspace grows to its shapes); it is counted and printed, not asserted.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "harness/fixtures.h"
#include "vla/policy/heads/flow_head.h"

namespace {
std::atomic<long> g_news{0};

void* counted_alloc(std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace

// Every replaceable form is replaced, so whatever operator new hands out is released by the
// matching operator delete here (malloc ↔ free), including the nothrow and sized variants the
// library may pick. noinline keeps gcc from pairing an inlined malloc with a library delete
// (-Wmismatched-new-delete).
__attribute__((noinline)) void* operator new(std::size_t n) {
  return counted_alloc(n);
}
__attribute__((noinline)) void* operator new[](std::size_t n) {
  return counted_alloc(n);
}
__attribute__((noinline)) void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_news.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
__attribute__((noinline)) void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  g_news.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
__attribute__((noinline)) void operator delete(void* p) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete[](void* p) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}

namespace vla::bench {
namespace {

// A tiny flow policy, its encoded prefix and a chunk to integrate: what both tests count in.
class HotLoopAllocations : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_NE(flow, nullptr);
    ctx = policy->encode_prefix(policy->make_batch({bench_observation(config)}));
  }
  policy::PolicyConfig config = tiny_config("flow");
  std::shared_ptr<policy::Policy> policy = make_bench_policy(config, 5);
  policy::FlowMatchingHead* flow =
      dynamic_cast<policy::FlowMatchingHead*>(policy->model()->head.get());
  torch::InferenceMode guard;
  policy::HeadContext ctx;
  torch::Tensor a = torch::randn({1, config.chunk_size, config.action_dim});
  torch::Tensor tau = torch::zeros({1});
};

TEST_F(HotLoopAllocations, EulerUpdateAllocatesNothing) {
  torch::Tensor v = flow->velocity(ctx, a, tau).clone();
  const torch::Tensor before = a.clone();

  const long n0 = g_news.load();
  policy::FlowMatchingHead::euler_update(a, v, 0.1);
  const long update_news = g_news.load() - n0;
  EXPECT_EQ(update_news, 0) << "the Euler update must reuse its buffers";
  EXPECT_TRUE(torch::allclose(a, before + 0.1 * v));  // it did update: a += 0.1 v
}

TEST_F(HotLoopAllocations, WholeExpertStepAllocatesNothingAfterTheFirst) {
  const torch::Tensor start = a.clone();
  const double dt = 1.0 / static_cast<double>(config.flow.steps);

  auto prepared = flow->prepare(ctx);
  ASSERT_TRUE(prepared.kernel) << "the flow expert should run its inference kernel here";
  const long n0 = g_news.load();
  flow->step(ctx, a, tau, 0.0, dt, prepared);  // the chunk's first step grows the workspace
  const long first_news = g_news.load() - n0;

  long step_news = 0;
  for (int k = 1; k < config.flow.steps; ++k) {
    const long n1 = g_news.load();
    flow->step(ctx, a, tau, k * dt, dt, prepared);
    step_news += g_news.load() - n1;
  }
  RecordProperty("first_step_operator_new_calls", static_cast<int>(first_news));
  std::printf("[ info ] operator new calls: first step %ld, the %ld later steps %ld\n", first_news,
              static_cast<long>(config.flow.steps - 1), step_news);
  EXPECT_EQ(step_news, 0) << "an expert step after the first must not allocate";
  EXPECT_NEAR(tau.item<double>(), (config.flow.steps - 1) * dt, 1e-6);  // the steps did run

  // The counted steps are the real integration: they end where integrate() ends.
  torch::Tensor reference = flow->integrate(ctx, start);
  EXPECT_LT((reference - a).abs().max().item<double>(), 1e-6);
  EXPECT_GT((a - start).abs().max().item<double>(), 1e-4);
}

}  // namespace
}  // namespace vla::bench
