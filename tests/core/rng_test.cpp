#include "vla/core/rng.h"

#include <gtest/gtest.h>

#include <set>

#include "vla/core/error.h"
#include "vla/core/log.h"

namespace {

TEST(Rng, SameSeedSameSequence) {
  vla::Rng a(7), b(7), c(8);
  std::vector<double> xa, xb, xc;
  for (int i = 0; i < 100; ++i) {
    xa.push_back(a.uniform());
    xb.push_back(b.uniform());
    xc.push_back(c.uniform());
  }
  EXPECT_EQ(xa, xb);
  EXPECT_NE(xa, xc);
}

TEST(Rng, MixSeedSeparatesStreams) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 0; s < 100; ++s)
    for (std::uint64_t stream = 0; stream < 10; ++stream) seen.insert(vla::mix_seed(s, stream));
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_EQ(vla::mix_seed(1, 2), vla::mix_seed(1, 2));
}

TEST(Rng, SeedEverythingIsReproducible) {
  auto a = vla::seed_everything(42);
  auto b = vla::seed_everything(42);
  EXPECT_EQ(a.next_u64(), b.next_u64());
  EXPECT_NE(vla::seed_everything(43).next_u64(), vla::seed_everything(42).next_u64());
}

TEST(Log, RejectsUnknownLevel) {
  EXPECT_NO_THROW(vla::log::set_level("warn"));
  EXPECT_NO_THROW(vla::log::set_level("off"));
  EXPECT_THROW(vla::log::set_level("loud"), vla::Error);
  vla::log::set_level("info");
}

}  // namespace
