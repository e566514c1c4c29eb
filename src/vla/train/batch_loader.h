// BatchLoader: prepares training batches on background threads (decode + augmentation, no
// torch) into a bounded queue, in a fixed order.
//
// Determinism: batch k is a pure function of (sources, weights, seed, k) — build() — so the
// worker count and thread timing never change what the trainer sees, and resuming needs only
// the cursor k. Batch k draws its source by weight from Rng(mix_seed(seed, k)); its j-th example
// is position p = k·B + j of that source's stream, which walks a fresh seeded permutation of the
// source every epoch (every example once per epoch for a single-source stage).
//
// Data parallelism: with shard_count = N ranks, batch k is a global batch of N·B examples that
// every rank draws identically (same source, same positions, same augmentation per position);
// rank r builds only its slice j ∈ [r·B, (r+1)·B). So N ranks of B examples see exactly what one
// process of N·B would, and the cursor (the global batch index) resumes any rank.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "vla/train/data_config.h"
#include "vla/train/example_source.h"

namespace vla::train {

struct LoaderBatch {
  std::int64_t index = 0;
  std::size_t source = 0;  // which of the loader's sources it came from
  std::vector<Example> examples;
};

class BatchLoader {
 public:
  struct Options {
    std::int64_t batch_size = 8;  // per rank (the micro-batch one process trains on)
    int shard_rank = 0;           // this rank's slice of each global batch
    int shard_count = 1;          // ranks sharing the global batch (world size)
    int workers = 1;
    int queue_depth = 4;
    std::uint64_t seed = 0;
    AugmentConfig augment;
  };
  using Sources = std::vector<std::shared_ptr<const ExampleSource>>;

  // Starts the workers at batch `start` (the resume cursor).
  BatchLoader(Sources sources, std::vector<double> weights, Options options, std::int64_t start);
  ~BatchLoader();  // stops and joins the workers
  BatchLoader(const BatchLoader&) = delete;
  BatchLoader& operator=(const BatchLoader&) = delete;

  // The batch at cursor() (blocks until ready), then advances. Rethrows a worker's error.
  LoaderBatch next();
  std::int64_t cursor() const { return cursor_; }

  static LoaderBatch build(const Sources& sources, const std::vector<double>& weights,
                           const Options& options, std::int64_t index);

 private:
  void work();

  Sources sources_;
  std::vector<double> weights_;
  Options options_;
  std::int64_t cursor_;
  std::int64_t next_to_build_;
  bool stop_ = false;
  std::map<std::int64_t, LoaderBatch> ready_;
  std::map<std::int64_t, std::exception_ptr> errors_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::thread> threads_;
};

}  // namespace vla::train
