// The train/test split of seed 001 §5.1.4 (80/20 with seed 42) as a pure function of
// (n, test_fraction, seed). It lives in data, below both train and eval, so training and offline
// evaluation always hold out the same rows. Units are frames (or images, for QA sets) and whole
// episodes for episode sets, so no frame of a test episode is ever trained on.
//
// Contract: indices 0..n-1 are shuffled by seeded_permutation; the first round(n·test_fraction)
// go to `test`, the rest to `train`; both lists are sorted ascending, disjoint, and together hold
// every index once. Throws vla::Error (invalid argument) when test_fraction is outside [0, 1].
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vla::data {

struct Split {
  std::vector<std::size_t> train, test;
};

Split split_indices(std::size_t n, double test_fraction, std::uint64_t seed);

// A seeded permutation of 0..n-1: Fisher–Yates driven by Rng(seed).next_u64() with a modulo (bias
// < 2^-40 for any dataset size here). Unlike std::shuffle / uniform_int_distribution it is
// specified exactly, so splits never depend on the standard library.
std::vector<std::size_t> seeded_permutation(std::size_t n, std::uint64_t seed);

}  // namespace vla::data
