#include "vla/train/lr_schedule.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vla::train {

void ScheduleConfig::validate() const {}  // checked with its full key in TrainConfig

double learning_rate(const ScheduleConfig& s, double base_lr, std::int64_t step,
                     std::int64_t total_steps) {
  // (step + 1) so the first update of a warmup already moves (HF's get_*_schedule_with_warmup).
  if (step < s.warmup_steps) return base_lr * static_cast<double>(step + 1) / (s.warmup_steps + 1);
  if (s.kind == "constant") return base_lr;
  const std::int64_t decay_steps = std::max<std::int64_t>(1, total_steps - s.warmup_steps);
  const double t = std::clamp(
      static_cast<double>(step - s.warmup_steps) / static_cast<double>(decay_steps), 0.0, 1.0);
  const double floor = base_lr * s.min_lr_ratio;
  if (s.kind == "linear") return floor + (base_lr - floor) * (1.0 - t);
  return floor + (base_lr - floor) * 0.5 * (1.0 + std::cos(std::numbers::pi * t));
}

}  // namespace vla::train
