#include "vla/train/batch_loader.h"

#include <numeric>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/data/split.h"
#include "vla/train/augment.h"

namespace vla::train {

BatchLoader::BatchLoader(Sources sources, std::vector<double> weights, Options options,
                         std::int64_t start)
    : sources_(std::move(sources)),
      weights_(std::move(weights)),
      options_(std::move(options)),
      cursor_(start),
      next_to_build_(start) {
  if (options_.shard_count < 1 || options_.shard_rank < 0 ||
      options_.shard_rank >= options_.shard_count) {
    throw_invalid_argument("BatchLoader: shard_rank must be in [0, shard_count)");
  }
  if (sources_.empty() || sources_.size() != weights_.size()) {
    throw_invalid_argument("BatchLoader: one weight per source, at least one source");
  }
  for (const auto& s : sources_) {
    if (s->size() == 0) {
      throw_bad_config("data: the training split of '" + s->path() +
                       "' is empty (too few frames/episodes for data.test_fraction)");
    }
  }
  for (int i = 0; i < options_.workers; ++i) threads_.emplace_back([this] { work(); });
}

BatchLoader::~BatchLoader() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  for (auto& t : threads_) t.join();
}

void BatchLoader::work() {
  while (true) {
    std::int64_t index = 0;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return stop_ || next_to_build_ < cursor_ + options_.queue_depth; });
      if (stop_) return;
      index = next_to_build_++;
    }
    LoaderBatch batch;
    std::exception_ptr error;
    try {
      batch = build(sources_, weights_, options_, index);
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      if (error) {
        errors_[index] = error;
      } else {
        ready_[index] = std::move(batch);
      }
    }
    changed_.notify_all();
  }
}

LoaderBatch BatchLoader::next() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return ready_.count(cursor_) > 0 || errors_.count(cursor_) > 0; });
  if (auto e = errors_.find(cursor_); e != errors_.end()) std::rethrow_exception(e->second);
  LoaderBatch out = std::move(ready_.at(cursor_));
  ready_.erase(cursor_);
  ++cursor_;
  lock.unlock();
  changed_.notify_all();
  return out;
}

LoaderBatch BatchLoader::build(const Sources& sources, const std::vector<double>& weights,
                               const Options& o, std::int64_t index) {
  const std::uint64_t batch_seed = mix_seed(o.seed, static_cast<std::uint64_t>(index));
  Rng pick(batch_seed);
  LoaderBatch out;
  out.index = index;
  if (sources.size() > 1) {
    const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
    double u = pick.uniform(0.0, total);
    out.source = sources.size() - 1;
    for (std::size_t s = 0; s < sources.size(); ++s) {
      if (u < weights[s]) {
        out.source = s;
        break;
      }
      u -= weights[s];
    }
  }
  const ExampleSource& src = *sources[out.source];
  const auto n = static_cast<std::int64_t>(src.size());
  std::int64_t perm_epoch = -1;
  std::vector<std::size_t> perm;
  const std::int64_t global = o.batch_size * o.shard_count;
  const std::int64_t first = o.batch_size * o.shard_rank;
  for (std::int64_t j = first; j < first + o.batch_size; ++j) {
    const std::int64_t p = index * global + j;
    const std::int64_t epoch = p / n;
    if (epoch != perm_epoch) {
      const std::uint64_t stream = mix_seed(o.seed ^ 0x5eed5eedULL, out.source);
      perm = vla::data::seeded_permutation(src.size(),
                                           mix_seed(stream, static_cast<std::uint64_t>(epoch)));
      perm_epoch = epoch;
    }
    Example e = src.get(perm[static_cast<std::size_t>(p % n)]);
    if (o.augment.any()) {
      Rng rng(mix_seed(batch_seed, static_cast<std::uint64_t>(j) + 1));
      for (auto& [name, image] : e.observation.images) image = augment_image(image, o.augment, rng);
      // Drawn after the jitter, so configs without hflip keep their augmentation stream.
      if (o.augment.hflip > 0 && rng.uniform(0.0, 1.0) < o.augment.hflip && src.mirror(e)) {
        for (auto& [name, image] : e.observation.images) image = mirror_image(image);
      }
    }
    out.examples.push_back(std::move(e));
  }
  return out;
}

}  // namespace vla::train
