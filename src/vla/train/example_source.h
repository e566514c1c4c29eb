// Training examples, torch-free: what the loader threads decode and augment before the trainer
// turns them into a PolicyBatch. One ExampleSource per (dataset, split half):
//   frames    seed-001 frame set (labels.csv + PNG): image + instruction -> JSON command text
//   episodes  HDF5 episodes: image (+ state) + instruction at step t -> the action chunk
//             actions[t .. t+H-1] [H, D] (continuous heads) or the JSON command text at t
//   qa        caption / QA set (CSV image_file_name,question,answer + PNG): image + question ->
//             answer text (text_loss)
//   motion    HDF5 arm episodes: image (+ state) + instruction at step t -> the low-level motion
//             description of the chunk from t (data/motion_description.h; text_loss), InstructVLA's
//             stage-1 language labels
//   annotations HDF5 arm episodes' VLA-IT annotations (annotation_source.h): first frame +
//             prompt -> caption / answer / rewritten command / explicit task (text_loss)
//   stills    HDF5 episodes whose states carry the privileged auxiliary targets (a still-frame
//             set, `vla record --stills`): image -> those targets (Policy::aux_loss alone). Its
//             chunks are never a loss target; they only join the action normalizer's statistics
// The train/test split is made here (split.h): by image for frames and qa (a QA set asks several
// questions per image; they all fall on one side), by episode for episodes. get() is const and
// thread-safe.
//
// Chunks past an episode's end are padded with zeros by default (`data.chunk_pad: zero`): an
// episode ends when the robot has stopped at its target, so "command zero velocity" is what
// truly follows, while repeating the last action would teach the robot to keep creeping
// forward. `last` repeats the final action (for interfaces where zero is not a rest command).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "vla/core/observation.h"
#include "vla/train/data_config.h"

namespace vla::train {

struct Example {
  Observation observation;
  std::vector<float> actions;  // [H·D] raw, row-major (continuous targets); else empty
  std::string text;            // JSON command (frames / json episodes) or answer (qa)
};

class ExampleSource {
 public:
  virtual ~ExampleSource() = default;
  virtual std::size_t size() const = 0;
  virtual Example get(std::size_t index) const = 0;
  // Raw targets without decoding images (normalizer fitting): the chunk [H·D] and the state.
  // False when the source has no continuous actions.
  virtual bool action_sample(std::size_t index, std::vector<float>& chunk,
                             std::vector<double>& state) const {
    return false;
  }
  // Rewrites `example`'s target into the one for its left-right mirror image (the images are
  // mirrored by the caller): true when the source knows that target, false (example untouched)
  // when it does not, and then the example must not be mirrored. Frame sets: the turn toward a
  // visible target changes direction (sim::World::mirror). QA answers and twist episodes
  // (whose search turn has one direction) are never mirrored.
  virtual bool mirror(Example& example) const { return false; }
  // Every instruction / command / question / answer text (tokenizer training).
  virtual std::vector<std::string> texts() const = 0;
  const std::string& kind() const { return kind_; }
  const std::string& path() const { return path_; }

 protected:
  ExampleSource(std::string kind, std::string path)
      : kind_(std::move(kind)), path_(std::move(path)) {}

 private:
  std::string kind_, path_;
};

// What the policy needs from its data.
struct SampleSpec {
  // The Observation::images keys the policy reads (PolicyConfig::cameras). Episodes give each
  // its own recording: "front" is Episode::front, any other name Episode::cameras[name].
  // Frames and QA sets hold one image per row: they take exactly one camera (or none listed:
  // the row's image goes to "front").
  std::vector<std::string> cameras = {"front"};
  bool continuous = true;       // chunk targets [H, D] (else a JSON command text)
  std::int64_t chunk_size = 1;  // H
  std::int64_t action_dim = 2;  // D
  std::string chunk_pad = "zero";
  double audio_window_s = 0.0;  // > 0: Observation::audio gets this much of the sound track
};

struct SplitSources {
  std::shared_ptr<const ExampleSource> train, test;
  std::size_t units = 0;  // frames or episodes in the dataset
};

// Opens the dataset and splits it. Throws vla::Error naming the directory / file / row and what
// is wrong (missing labels.csv, an image that does not exist, a twist dataset for a JSON head, an
// episode without one of spec.cameras — naming it and the cameras the episode has —, a frame or
// QA set for a policy with several cameras, …).
SplitSources open_source(const DataSourceConfig& source, const DataConfig& data,
                         const SampleSpec& spec);

}  // namespace vla::train
