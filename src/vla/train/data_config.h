// The data part of a training recipe (train_config.h): sources, the split, chunk padding,
// augmentation and the loader. Torch-free, so the loader threads and their tests need no torch.
#pragma once

#include <cstdint>
#include <string>

namespace vla::train {

// Image augmentation, applied in the loader threads to training samples only.
struct AugmentConfig {
  int shift_px = 0;         // random translation by up to ±shift_px (edge pixels repeat)
  double brightness = 0.0;  // pixel scale 1 + U(−b, b)
  double contrast = 0.0;    // blend with the image mean by 1 + U(−c, c)
  double saturation = 0.0;  // blend with grey by 1 + U(−s, s)
  // Chance of a left-right mirror, for examples whose target has a mirror image
  // (ExampleSource::mirror: frame sets, whose turn toward a visible target changes direction).
  // Other examples are never mirrored.
  double hflip = 0.0;
  template <class V>
  void visit(V& v) {
    v("shift_px", shift_px);
    v("brightness", brightness);
    v("contrast", contrast);
    v("saturation", saturation);
    v("hflip", hflip);
  }
  void validate() const;
  bool any() const {
    return shift_px > 0 || brightness > 0 || contrast > 0 || saturation > 0 || hflip > 0;
  }
};

// One dataset in a stage's mix.
struct DataSourceConfig {
  // "frames" (labels.csv + PNG) | "episodes" (HDF5) | "qa" (QA CSV + PNG) | "motion" (HDF5
  // arm episodes: the motion description of each step's chunk, a language target) |
  // "annotations" (HDF5 arm episodes: their VLA-IT caption / QA / rewrite / context texts) |
  // "stills" (HDF5 episodes with privileged targets, e.g. `vla record --stills`: only the
  // auxiliary-target readout of the camera tokens trains on them, policy.aux_state_dims)
  std::string kind;
  std::string path;     // dataset directory
  double weight = 1.0;  // relative share of batches drawn from this source
  template <class V>
  void visit(V& v) {
    v("kind", kind);
    v("path", path);
    v("weight", weight);
  }
  void validate() const;
};

struct DataConfig {
  std::string kind = "episodes";  // the implicit source of stages without a data mix
  std::string path;
  double test_fraction = 0.2;      // seed 001 §5.1.4: 80/20 …
  std::uint64_t split_seed = 42;   // … with seed 42; by frame for frames/qa, by episode
  std::string chunk_pad = "zero";  // action chunks past an episode's end: "zero" | "last"
  AugmentConfig augment;
  int workers = 1;      // loader threads (decode + augmentation, torch-free)
  int queue_depth = 4;  // batches prepared ahead of the training step
  int val_batches = 4;  // validation batches per source (fixed samples, no augmentation)
  template <class V>
  void visit(V& v) {
    v("kind", kind);
    v("path", path);
    v("test_fraction", test_fraction);
    v("split_seed", split_seed);
    v("chunk_pad", chunk_pad);
    v("augment", augment);
    v("workers", workers);
    v("queue_depth", queue_depth);
    v("val_batches", val_batches);
  }
  void validate() const;
};

}  // namespace vla::train
