#include "vla/nn/packed_weights.h"

#include <array>
#include <cstring>
#include <mutex>
#include <unordered_map>

#include "vla/nn/blas.h"

namespace vla::nn {
namespace {

constexpr int kSamples = 32;

struct Entry {
  torch::Tensor owner;   // the weight's tensor (its identity: the same TensorImpl)
  c10::Storage storage;  // keeps the storage (and so the address) alive, even after set_data
  std::int64_t n = 0, k = 0;
  std::int64_t version = 0;
  std::array<float, kSamples> samples{};
  std::shared_ptr<const PackedB> packed;
};

struct Cache {
  std::mutex mutex;
  std::unordered_map<const float*, Entry> entries;
};

Cache& cache() {
  static Cache* c = new Cache;  // never destroyed: kernels may run during static destruction
  return *c;
}

std::array<float, kSamples> sample(const float* w, std::int64_t count) {
  std::array<float, kSamples> s{};
  for (int i = 0; i < kSamples; ++i)
    s[static_cast<std::size_t>(i)] = w[(count - 1) * i / (kSamples - 1)];
  return s;
}

bool same(const std::array<float, kSamples>& a, const std::array<float, kSamples>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(float) * kSamples) == 0;  // bitwise: NaN-safe
}

}  // namespace

std::shared_ptr<const PackedB> packed_weight(const torch::Tensor& owner, const float* w,
                                             std::int64_t n, std::int64_t k) {
  if (!packed_gemm_enabled() || n <= 0 || k <= 0) return nullptr;
  // Inference tensors have no version counter (and can change only inside InferenceMode, by an
  // explicit in-place write): the samples alone decide for them.
  const std::int64_t version = owner.is_inference() ? -1 : owner._version();
  Cache& c = cache();
  std::lock_guard<std::mutex> lock(c.mutex);
  auto it = c.entries.find(w);
  if (it != c.entries.end()) {
    Entry& e = it->second;
    if (e.owner.unsafeGetTensorImpl() == owner.unsafeGetTensorImpl() &&
        e.storage.unsafeGetStorageImpl() == owner.storage().unsafeGetStorageImpl() && e.n == n &&
        e.k == k && e.version == version && same(e.samples, sample(w, n * k)))
      return e.packed;
  } else {
    // A miss: drop entries whose weights died (only the cache still holds their storage).
    for (auto i = c.entries.begin(); i != c.entries.end();) {
      if (i->second.owner.use_count() <= 1 || i->second.storage.use_count() <= 1) {
        i = c.entries.erase(i);
      } else {
        ++i;
      }
    }
  }
  auto packed = std::make_shared<PackedB>();
  pack_b(true, n, k, w, k, *packed);
  Entry& e = c.entries[w];
  e.owner = owner;
  e.storage = owner.storage();
  e.n = n;
  e.k = k;
  e.version = version;
  e.samples = sample(w, n * k);
  e.packed = packed;
  return packed;
}

void weight_product(const torch::Tensor& owner, const float* w, std::int64_t n, std::int64_t k,
                    const float* x, std::int64_t m, std::int64_t ldx, float beta, float* y,
                    std::int64_t ldy) {
  if (m > 0) {
    if (auto packed = packed_weight(owner, w, n, k)) {
      gemm_packed(m, 1.0f, x, ldx, *packed, beta, y, ldy);
      return;
    }
  }
  gemm_rm(true, m, n, k, 1.0f, x, ldx, w, k, beta, y, ldy);
}

std::size_t packed_weight_count() {
  Cache& c = cache();
  std::lock_guard<std::mutex> lock(c.mutex);
  return c.entries.size();
}

void clear_packed_weights() {
  Cache& c = cache();
  std::lock_guard<std::mutex> lock(c.mutex);
  c.entries.clear();
}

}  // namespace vla::nn
