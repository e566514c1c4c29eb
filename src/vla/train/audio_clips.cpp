#include "vla/train/audio_clips.h"

#include <algorithm>
#include <atomic>
#include <thread>

#include "vla/core/progress.h"

namespace vla::train {

audio::CorpusOptions AudioCorpusConfig::options() const {
  audio::CorpusOptions o;
  o.clip_s = clip_s;
  o.max_sounds = static_cast<int>(max_sounds);
  o.silence_fraction = silence_fraction;
  o.min_snr_db = min_snr_db;
  o.max_snr_db = max_snr_db;
  o.speech_dir = speech_bank;
  o.seed = static_cast<std::uint64_t>(seed);
  return o;
}

ClipPool render_clip_pool(const audio::SoundCorpus& corpus, audio::CorpusSplit split,
                          std::int64_t first, std::int64_t count, int threads,
                          const std::string& what) {
  const std::int64_t samples = static_cast<std::int64_t>(
      std::lround(corpus.options().clip_s * corpus.options().sample_rate_hz));
  const auto classes = static_cast<std::int64_t>(corpus.classes().size());
  ClipPool pool;
  pool.waves = torch::zeros({count, samples});
  pool.labels = torch::zeros({count, classes});
  pool.captions.resize(static_cast<std::size_t>(count));
  pool.label_sets.resize(static_cast<std::size_t>(count));
  float* waves = pool.waves.data_ptr<float>();
  float* labels = pool.labels.data_ptr<float>();
  auto render_one = [&](std::int64_t i) {
    audio::CorpusClip c = corpus.clip(split, static_cast<std::uint64_t>(first + i));
    const auto n =
        std::min<std::int64_t>(samples, static_cast<std::int64_t>(c.clip.samples.size()));
    std::copy_n(c.clip.samples.begin(), n, waves + i * samples);
    for (audio::SoundKind k : c.labels) labels[i * classes + corpus.class_index(k)] = 1.0f;
    pool.captions[static_cast<std::size_t>(i)] = std::move(c.caption);
    pool.label_sets[static_cast<std::size_t>(i)] = std::move(c.labels);
  };
  std::atomic<std::int64_t> next{0}, done{0};
  std::vector<std::thread> workers;
  for (int t = 1; t < std::max(1, threads); ++t) {
    workers.emplace_back([&] {
      for (std::int64_t i = next++; i < count; i = next++) {
        render_one(i);
        ++done;
      }
    });
  }
  // The calling thread renders too and alone draws the bar (ProgressBar is not thread-safe).
  ProgressBar::Options bar_options;
  bar_options.unit = "clips";
  ProgressBar bar(what, count, bar_options);
  std::int64_t shown = 0;
  for (std::int64_t i = next++; i < count; i = next++) {
    render_one(i);
    const std::int64_t d = ++done;
    bar.advance(d - shown);
    shown = d;
  }
  for (auto& w : workers) w.join();
  bar.advance(done.load() - shown);
  bar.finish();
  return pool;
}

}  // namespace vla::train
