// The PPO run's metrics.jsonl: one JSON object per iteration, appended and flushed as training
// goes (a crash loses at most the line being written). Keys: iteration, step (environment steps
// so far), phase, episode_return and episode_length (means over the logged episode window;
// absent until an episode has finished), episodes (finished so far), policy_loss, value_loss,
// entropy, kl, clip_fraction, grad_norm, lr, action_std, steps_per_s, collect_s, learn_s and
// terms (the task's RlStepResult::terms, averaged over the iteration's steps).
// On resume the lines after the checkpoint's iteration are dropped (that part is redone), so the
// file describes one run. write_reward_plot renders reward.png (episode return against step).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace vla::train::rl {

struct IterationRecord {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  std::int64_t iteration = 0, step = 0, episodes = 0;
  int phase = 1;
  double episode_return = kNone, episode_length = kNone;
  double policy_loss = kNone, value_loss = kNone, entropy = kNone, kl = kNone;
  double clip_fraction = kNone, grad_norm = kNone, lr = kNone, action_std = kNone;
  double steps_per_s = kNone, collect_s = kNone, learn_s = kNone;
  std::map<std::string, double> terms;
};

class PpoMetricsLog {
 public:
  // keep_through_iteration < 0: a fresh run (the file is emptied); else lines of later
  // iterations are dropped (resume).
  PpoMetricsLog(std::filesystem::path path, std::int64_t keep_through_iteration);
  void append(const IterationRecord& record);
  // Episode return against step, written atomically as a PNG.
  void write_reward_plot(const std::filesystem::path& png) const;

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::vector<double> steps_, returns_;  // for the plot, kept lines included
};

}  // namespace vla::train::rl
