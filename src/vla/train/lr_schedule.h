// Learning-rate schedules: linear warmup from 0 over warmup_steps, then cosine or linear decay
// to lr·min_lr_ratio at the stage's last step, or constant. Torch-free; step is 0-based within
// the stage.
#pragma once

#include <cstdint>
#include <string>

namespace vla::train {

struct ScheduleConfig {
  std::string kind = "cosine";  // "cosine" | "linear" | "constant" (after the warmup)
  std::int64_t warmup_steps = 0;
  double min_lr_ratio = 0.0;  // cosine/linear end at lr * min_lr_ratio
  template <class V>
  void visit(V& v) {
    v("kind", kind);
    v("warmup_steps", warmup_steps);
    v("min_lr_ratio", min_lr_ratio);
  }
  void validate() const;
};

double learning_rate(const ScheduleConfig& schedule, double base_lr, std::int64_t step,
                     std::int64_t total_steps);

}  // namespace vla::train
