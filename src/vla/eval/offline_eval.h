// The seed-001 offline protocol (§4.5) on a frame dataset's test split:
//   for each test frame: k sampled commands → polar coordinates (invalid → [0, 0]) → majority
//   vote → pose simulation of the winner and of the label from (0, 0, 0) → Riemannian distance,
//   distance error (pred − label, m) and rotation error (pred − label, degrees).
// Also: JSON validity rate over all k·N samples, and per-category accuracy: the category the k
// samples vote for without looking at the label (vote_category, command_category.h) equals the
// label's. The Riemannian figures keep the seed's label-aware polar vote.
// max_frames > 0 evaluates a subset: the first max_frames test frames in the split's shuffled
// order (so every category is represented), reported in dataset order.
//
// Needs a JSON-command policy (head "json") in eval mode; throws vla::Error otherwise, and for a
// dataset whose labels do not parse (naming the CSV row) or whose images cannot be read.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "vla/policy/policy.h"

namespace vla::eval {

struct OfflineConfig {
  int samples = 10;            // k (seed: 10)
  double temperature = 0.0;    // <= 0: the policy's json.temperature, or 1.0 if that is greedy
  double test_fraction = 0.2;  // seed §5.1.4: 80/20
  std::uint64_t split_seed = 42;
  double alpha = 1.0;              // rotation weight of the Riemannian distance
  bool require_label_keys = true;  // the seed's "label keys present" validity rule
  std::uint64_t seed = 0;          // sampling RNG
  int max_frames = 0;              // > 0: a seeded subset of max_frames test frames
  template <class V>
  void visit(V& v) {
    v("samples", samples);
    v("temperature", temperature);
    v("test_fraction", test_fraction);
    v("split_seed", split_seed);
    v("alpha", alpha);
    v("require_label_keys", require_label_keys);
    v("seed", seed);
    v("max_frames", max_frames);
  }
  void validate() const;  // throws kBadConfig naming the field
};

struct OfflineSample {
  std::string image_file_name, instruction, label;
  std::string prediction;  // the text the seed's polar vote elects (Riemannian, errors)
  std::string label_category;
  std::string predicted_category;  // vote_category over the k samples; "invalid" if none parse
  int valid_samples = 0;           // of k, label-consistent
  int schema_valid = 0;            // of k, parse as a command
  int votes = 0;                   // samples that agree with the winner
  double riemannian = 0.0;
  double distance_error_m = 0.0;    // predicted − label distance
  double rotation_error_deg = 0.0;  // predicted − label rotation, CCW positive
};

struct CategoryAccuracy {
  int n = 0, correct = 0;
  double accuracy() const { return n > 0 ? static_cast<double>(correct) / n : 0.0; }
};

struct OfflineResult {
  std::filesystem::path frames_dir;
  OfflineConfig config;
  double temperature = 0.0;  // the one actually used
  std::size_t dataset_frames = 0, test_frames = 0;
  std::vector<OfflineSample> samples;
  std::map<std::string, CategoryAccuracy> per_category;  // keyed by label category
  CategoryAccuracy overall;                              // category accuracy over all frames
  long long total_samples = 0, schema_valid_samples = 0, valid_samples = 0;
  double json_validity() const {
    return total_samples > 0 ? static_cast<double>(schema_valid_samples) / total_samples : 0.0;
  }
  double mean_riemannian = 0.0, mean_abs_distance_error_m = 0.0, mean_abs_rotation_error_deg = 0.0;
  int exact_matches = 0;  // voted polar coordinate equals the label's
};

// `on_frame(done, total)` is called after every frame (progress bars).
OfflineResult run_offline(const policy::Policy& policy, const std::filesystem::path& frames_dir,
                          const OfflineConfig& config,
                          const std::function<void(int, int)>& on_frame = {});

}  // namespace vla::eval
