// The sound corpus as training data: recipe keys for vla/audio/corpus.h and a pool of clips
// rendered once into one tensor (synthesis costs milliseconds per clip, more than a training
// step spends on it, so the pool is made up front on every core and reused across epochs).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "vla/audio/corpus.h"

namespace vla::train {

struct AudioCorpusConfig {
  double clip_s = 1.0;
  std::int64_t max_sounds = 3;
  double silence_fraction = 0.04;
  double min_snr_db = -5.0, max_snr_db = 25.0;
  std::string speech_bank;  // a `vla sounds --speech N` bank; empty = no speech class
  std::int64_t seed = 0;
  template <class V>
  void visit(V& v) {
    v("clip_s", clip_s);
    v("max_sounds", max_sounds);
    v("silence_fraction", silence_fraction);
    v("min_snr_db", min_snr_db);
    v("max_snr_db", max_snr_db);
    v("speech_bank", speech_bank);
    v("seed", seed);
  }
  void validate() const {}  // SoundCorpus checks the values and names the bad one
  audio::CorpusOptions options() const;
};

struct ClipPool {
  torch::Tensor waves;   // [N, samples] float
  torch::Tensor labels;  // [N, classes] float multi-hot (corpus.class_index order)
  std::vector<std::string> captions;
  std::vector<std::vector<audio::SoundKind>> label_sets;
};

// Clips first..first+count-1 of `split`, rendered on `threads` threads, with a progress bar
// titled `what`.
ClipPool render_clip_pool(const audio::SoundCorpus& corpus, audio::CorpusSplit split,
                          std::int64_t first, std::int64_t count, int threads,
                          const std::string& what);

}  // namespace vla::train
