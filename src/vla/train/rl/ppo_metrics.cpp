#include "vla/train/rl/ppo_metrics.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/plot.h"
#include "vla/train/jsonl_resume.h"

namespace vla::train::rl {
namespace {

nlohmann::json iteration_json(const IterationRecord& r) {
  nlohmann::json j = {
      {"iteration", r.iteration}, {"step", r.step}, {"phase", r.phase}, {"episodes", r.episodes}};
  const std::pair<const char*, double> fields[] = {{"episode_return", r.episode_return},
                                                   {"episode_length", r.episode_length},
                                                   {"policy_loss", r.policy_loss},
                                                   {"value_loss", r.value_loss},
                                                   {"entropy", r.entropy},
                                                   {"kl", r.kl},
                                                   {"clip_fraction", r.clip_fraction},
                                                   {"grad_norm", r.grad_norm},
                                                   {"lr", r.lr},
                                                   {"action_std", r.action_std},
                                                   {"steps_per_s", r.steps_per_s},
                                                   {"collect_s", r.collect_s},
                                                   {"learn_s", r.learn_s}};
  for (const auto& [key, value] : fields) {
    if (std::isfinite(value)) j[key] = value;  // JSON has no NaN: absent means "none yet"
  }
  nlohmann::json terms = nlohmann::json::object();
  for (const auto& [name, value] : r.terms) {
    if (std::isfinite(value)) terms[name] = value;
  }
  j["terms"] = terms;
  return j;
}

}  // namespace

PpoMetricsLog::PpoMetricsLog(std::filesystem::path path, std::int64_t keep_through_iteration)
    : path_(std::move(path)) {
  if (keep_through_iteration >= 0) {
    rewrite_kept_jsonl(path_, "iteration", keep_through_iteration, [&](const nlohmann::json& j) {
      if (j.contains("episode_return")) {
        steps_.push_back(j.value("step", 0.0));
        returns_.push_back(j.at("episode_return").get<double>());
      }
    });
  } else {
    write_file_atomic(path_, "");
  }
  out_.open(path_, std::ios::app);
  if (!out_) throw_io("cannot append to " + path_.string());
}

void PpoMetricsLog::append(const IterationRecord& record) {
  out_ << iteration_json(record).dump() << "\n";
  out_.flush();
  if (!out_) throw_io("cannot append to " + path_.string());
  if (std::isfinite(record.episode_return)) {
    steps_.push_back(static_cast<double>(record.step));
    returns_.push_back(record.episode_return);
  }
}

void PpoMetricsLog::write_reward_plot(const std::filesystem::path& png) const {
  plot::LineChart chart;
  chart.title = "PPO: mean episode return";
  chart.x_label = "environment steps";
  chart.y_label = "return";
  chart.series.push_back({"episode return", steps_, returns_});
  write_file_atomic(png, encode_png(plot::render_line_chart(chart)));
}

}  // namespace vla::train::rl
