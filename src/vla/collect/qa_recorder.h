// Records the scene QA dataset (data/qa_dataset.h: DIR/qa.csv, DIR/images, DIR/qa_recording.json)
// from a world's simulator state, through its Recording's QA source (sim/recording.h; nav:
// sim/worlds/nav/scene_qa.h).
//
// Contract: row i belongs to scene i / questions_per_image, drawn from mix_seed(seed, scene);
// the same options give byte-identical files. A scene's PNG is written atomically first, then
// its rows are appended and fsynced, so a crash leaves at most a torn last line, which resuming
// drops: a re-run continues at the first missing row with no duplicates and no gaps.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>

#include "vla/data/qa_dataset.h"
#include "vla/sim/world.h"

namespace vla::collect {

struct QaRecorderOptions {
  int examples = 3000;  // rows wanted in DIR/qa.csv (existing rows count)
  int questions_per_image = 3;
  std::uint64_t seed = 0;
  bool held_out_questions = false;  // questions from the held-out paraphrases
  sim::EnvOptions env;
  std::function<void(int done, int total)> progress;  // optional, after every scene

  // Throws vla::Error (bad config) naming the field.
  void validate() const;
};

// Records (or resumes) DIR/qa.csv + DIR/images; returns the number of rows afterwards. Throws
// vla::Error: invalid argument when the world has no scene QA, bad file when DIR holds a
// recording made with different options.
int record_qa_dataset(const std::filesystem::path& dir, const sim::World& world,
                      const QaRecorderOptions& options);

}  // namespace vla::collect
