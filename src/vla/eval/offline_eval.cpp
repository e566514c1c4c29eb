#include "vla/eval/offline_eval.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/data/frame_dataset.h"
#include "vla/data/split.h"
#include "vla/eval/command_category.h"
#include "vla/eval/polar_vote.h"
#include "vla/eval/riemannian_distance.h"
#include "vla/policy/heads/json_head.h"

namespace vla::eval {

void OfflineConfig::validate() const {
  if (samples < 1 || samples > 1000) throw_bad_config("offline.samples must be in 1..1000");
  if (!(test_fraction > 0.0 && test_fraction <= 1.0)) {
    throw_bad_config("offline.test_fraction must be in (0, 1]");
  }
  if (!(alpha >= 0.0) || !std::isfinite(alpha)) throw_bad_config("offline.alpha must be >= 0");
  if (!std::isfinite(temperature)) throw_bad_config("offline.temperature must be finite");
  if (max_frames < 0) throw_bad_config("offline.max_frames must be >= 0");
}

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

JsonCommand parse_label(const data::FrameRecord& r, const std::filesystem::path& csv,
                        std::size_t row) {
  auto label = parse_json_command(r.output).command;
  if (!label) {
    throw_bad_file(csv.string() + ": row " + std::to_string(row + 2) + " (" + r.image_file_name +
                   "): column 'output' is not a valid JSON command: " + r.output);
  }
  return *label;
}

}  // namespace

OfflineResult run_offline(const policy::Policy& policy, const std::filesystem::path& frames_dir,
                          const OfflineConfig& config,
                          const std::function<void(int, int)>& on_frame) {
  config.validate();
  auto* head = dynamic_cast<policy::JsonCommandHead*>(policy.model()->head.get());
  if (head == nullptr) {
    throw_invalid_argument(
        "offline evaluation (seed-001 protocol) needs a JSON-command policy "
        "(head \"json\"); this policy's head is \"" +
        policy.config().head + "\"");
  }
  if (policy.model()->is_training()) {
    throw_invalid_argument("offline evaluation needs the policy in eval mode (model()->eval())");
  }
  const std::filesystem::path csv = frames_dir / data::kFrameCsvName;
  if (!std::filesystem::exists(csv)) {
    throw_io("offline evaluation: " + csv.string() +
             " does not exist (expected a seed-001 frame dataset: labels.csv + images/)");
  }
  const std::vector<data::FrameRecord> records = data::read_frame_csv(csv);
  if (records.empty()) throw_bad_file(csv.string() + ": the dataset has no rows");

  OfflineResult res;
  res.frames_dir = frames_dir;
  res.config = config;
  res.dataset_frames = records.size();
  const double policy_temp = policy.config().json.temperature;
  res.temperature = config.temperature > 0 ? config.temperature
                    : policy_temp > 0      ? policy_temp
                                           : 1.0;
  if (config.samples == 1 && config.temperature <= 0) res.temperature = 0.0;  // greedy

  std::vector<std::size_t> test =
      data::split_indices(records.size(), config.test_fraction, config.split_seed).test;
  if (config.max_frames > 0 && test.size() > static_cast<std::size_t>(config.max_frames)) {
    // A subset in the split's own shuffled order, not the first rows of the sorted test list:
    // recorders write a dataset grouped by target and category, so the first 60 sorted rows
    // are one target's not-visible / stop / centre frames and no "right" frame at all.
    const std::vector<std::size_t> order =
        data::seeded_permutation(records.size(), config.split_seed);
    test.assign(order.begin(), order.begin() + config.max_frames);
    std::sort(test.begin(), test.end());
  }
  res.test_frames = test.size();
  for (const char* c : kCommandCategories) res.per_category[c];

  torch::NoGradGuard no_grad;
  policy::EpisodeState state = policy.new_episode(config.seed);
  double sum_d = 0, sum_de = 0, sum_re = 0;
  int done = 0;
  for (std::size_t idx : test) {
    const data::FrameRecord& r = records[idx];
    const JsonCommand label = parse_label(r, csv, idx);
    Observation obs;
    const std::filesystem::path image = frames_dir / data::kFrameImageDir / r.image_file_name;
    if (!std::filesystem::exists(image)) {
      throw_io(csv.string() + ": row " + std::to_string(idx + 2) + ": image " + image.string() +
               " does not exist");
    }
    obs.images["front"] = to_rgb(read_png(image));  // as the trainer reads frames
    obs.instruction = r.instruction;

    policy::HeadContext ctx = policy.encode_prefix(policy.make_batch({obs}));
    const std::vector<std::string> texts =
        head->generate(ctx, config.samples, res.temperature, state.generator);

    OfflineSample s;
    s.image_file_name = r.image_file_name;
    s.instruction = r.instruction;
    s.label = r.output;
    s.label_category = command_category(label);
    std::vector<Polar> polars;
    std::vector<PolarPrediction> preds;
    std::vector<std::optional<JsonCommand>> commands;
    for (const std::string& t : texts) {
      preds.push_back(polar_of_prediction(t, label, config.require_label_keys));
      polars.push_back(preds.back().polar);
      commands.push_back(preds.back().command);
      s.schema_valid += preds.back().schema_valid ? 1 : 0;
      s.valid_samples += preds.back().valid ? 1 : 0;
    }
    const std::size_t win = vote_polar(polars);
    for (const Polar& p : polars) s.votes += p == polars[win] ? 1 : 0;
    s.prediction = texts[win];
    // The category is the policy's own (label-free) decision; see command_category.h.
    const std::optional<std::size_t> decided = vote_category(commands);
    s.predicted_category = decided ? command_category(*commands[*decided]) : "invalid";

    const Polar label_polar = polar_of(label);
    const Pose2D pred_pose = simulate_pose({polars[win]});
    const Pose2D label_pose = simulate_pose({label_polar});
    s.riemannian = riemannian_distance(pred_pose, label_pose, config.alpha);
    s.distance_error_m = polars[win].distance - label_polar.distance;
    s.rotation_error_deg = (polars[win].angle - label_polar.angle) * kDeg;

    CategoryAccuracy& cat = res.per_category[s.label_category];
    const bool correct = s.predicted_category == s.label_category;
    ++cat.n;
    ++res.overall.n;
    cat.correct += correct ? 1 : 0;
    res.overall.correct += correct ? 1 : 0;
    res.exact_matches += polars[win] == label_polar ? 1 : 0;
    res.total_samples += static_cast<long long>(texts.size());
    res.schema_valid_samples += s.schema_valid;
    res.valid_samples += s.valid_samples;
    sum_d += s.riemannian;
    sum_de += std::abs(s.distance_error_m);
    sum_re += std::abs(s.rotation_error_deg);
    res.samples.push_back(std::move(s));
    if (on_frame) on_frame(++done, static_cast<int>(test.size()));
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, res.samples.size()));
  res.mean_riemannian = sum_d / n;
  res.mean_abs_distance_error_m = sum_de / n;
  res.mean_abs_rotation_error_deg = sum_re / n;
  return res;
}

}  // namespace vla::eval
