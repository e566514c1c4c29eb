#include "vla/collect/frame_recorder.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/nav/instructions.h"
#include "vla/sim/worlds/nav/nav_expert.h"

namespace vla::collect {
namespace {

using sim::nav::NavCategory;
constexpr double kPi = std::numbers::pi;
constexpr double kCameraAhead = 0.195;  // front camera, metres ahead of the robot centre

// Bearing range (degrees, CCW positive) and camera distance range that aim at one category.
struct Aim {
  double bearing_lo, bearing_hi, distance_lo, distance_hi;
};

Aim aim_for(NavCategory category, const sim::nav::NavConfig& c, double rotate_from_m) {
  const double half_fov =
      std::atan(std::tan(c.fovy_deg * kPi / 360.0) * c.image_width / c.image_height) * 180.0 / kPi;
  const double half_band = std::atan(c.centre_band * std::tan(half_fov * kPi / 180.0)) * 180 / kPi;
  switch (category) {
    case NavCategory::kStop:
      return {-0.6 * half_band, 0.6 * half_band, 0.2, c.stop_radius_m};
    case NavCategory::kMoveForward:
      return {-0.6 * half_band, 0.6 * half_band, 0.45, 4.5};
    case NavCategory::kRotateLeft:
      return {half_band + 1.5, half_fov - 2.0, rotate_from_m, 4.0};
    case NavCategory::kRotateRight:
      return {-(half_fov - 2.0), -(half_band + 1.5), rotate_from_m, 4.0};
    case NavCategory::kNoTarget:
      return {half_fov + 8.0, 180.0, 0.5, 4.5};
  }
  return {};
}

}  // namespace

FrameCounts FrameCounts::proportional(int total_per_target) {
  FrameCounts c;
  const double unit = total_per_target / 7.0;
  c.stop = static_cast<int>(std::floor(unit));
  c.rotate_left = c.stop;
  c.rotate_right = c.stop;
  c.move_forward = static_cast<int>(std::floor(2 * unit));
  c.no_target = total_per_target - c.stop - c.rotate_left - c.rotate_right - c.move_forward;
  return c;
}

std::string frame_file_name(NavCategory category, const std::string& target, double distance_m,
                            int index) {
  const std::string n = std::to_string(index);
  switch (category) {
    case NavCategory::kNoTarget:
      return "no_" + target + "_" + n + ".png";
    case NavCategory::kRotateLeft:
      return "rotate_left_" + target + "_" + n + ".png";
    case NavCategory::kRotateRight:
      return "rotate_right_" + target + "_" + n + ".png";
    case NavCategory::kStop:
    case NavCategory::kMoveForward:
      break;
  }
  char distance[32];
  std::snprintf(distance, sizeof distance, "%.2f", std::round(distance_m * 100.0) / 100.0);
  return std::string(distance) + "_from_" + target + "_" + n + ".png";
}

std::vector<RecordedFrame> record_frame_dataset(const std::filesystem::path& dir,
                                                const FrameRecorderOptions& options) {
  if (!(options.rotate_from_m >= kMinRotateFromM && options.rotate_from_m <= kMaxRotateFromM)) {
    std::ostringstream m;  // shortest form of the bounds: [0.2, 3.5]
    m << "frames: the rotate frames' nearest distance must be in [" << kMinRotateFromM << ", "
      << kMaxRotateFromM << "] m, got " << std::to_string(options.rotate_from_m);
    throw Error(ErrorCategory::kInvalidArgument, m.str());
  }
  sim::nav::NavEnv env(options.env);
  const auto images = dir / data::kFrameImageDir;
  std::filesystem::create_directories(images);
  const auto split = options.held_out_instructions ? sim::nav::InstructionSplit::kHeldOut
                                                   : sim::nav::InstructionSplit::kTrain;
  const struct {
    NavCategory category;
    int count;
  } plan[] = {{NavCategory::kNoTarget, options.counts.no_target},
              {NavCategory::kStop, options.counts.stop},
              {NavCategory::kMoveForward, options.counts.move_forward},
              {NavCategory::kRotateLeft, options.counts.rotate_left},
              {NavCategory::kRotateRight, options.counts.rotate_right}};
  const int total = options.counts.total() * static_cast<int>(options.targets.size());

  std::vector<RecordedFrame> frames;
  for (std::size_t t = 0; t < options.targets.size(); ++t) {
    const std::string& target = options.targets[t];
    int distance_index = 0;  // stop and move share the "<d>_from_<target>_<i>" pattern
    for (const auto& step : plan) {
      const Aim aim = aim_for(step.category, options.env, options.rotate_from_m);
      for (int i = 1; i <= step.count; ++i) {
        const std::uint64_t frame_seed = mix_seed(
            mix_seed(mix_seed(options.seed, t), static_cast<std::uint64_t>(step.category)), i);
        bool placed = false;
        for (std::uint64_t attempt = 0; attempt < 200 && !placed; ++attempt) {
          Rng rng(mix_seed(frame_seed, attempt));
          sim::TaskSpec task;
          task.target = target;
          task.instruction = sim::nav::sample_instruction(target, split, frame_seed);
          env.reset(mix_seed(frame_seed, 1000 + attempt), task);
          // Half of the no-target frames keep the episode's random start pose (natural views);
          // every other frame is aimed at the goal by geometry.
          const bool keep_start = step.category == NavCategory::kNoTarget && rng.bernoulli(0.5);
          if (!keep_start) {
            const sim::nav::PlacedObject* goal = nullptr;
            for (const auto& o : env.objects()) {
              if (o.name == target) goal = &o;
            }
            const double distance = rng.uniform(aim.distance_lo, aim.distance_hi);
            double bearing = rng.uniform(aim.bearing_lo, aim.bearing_hi) * kPi / 180.0;
            if (step.category == NavCategory::kNoTarget && rng.bernoulli(0.5)) bearing = -bearing;
            const double around = rng.uniform(-kPi, kPi);
            const double reach =
                (goal->circle ? goal->half_x : goal->half_y) + distance + kCameraAhead;
            const double x = goal->x + reach * std::cos(around),
                         y = goal->y + reach * std::sin(around);
            const double yaw = std::atan2(goal->y - y, goal->x - x) - bearing;
            if (!env.place_robot(sim::Pose2{x, y, sim::wrap_angle(yaw)})) continue;
          }
          const sim::nav::TargetView view = env.goal_view();
          if (env.category(view) != step.category) continue;  // the camera decides the label
          const Observation obs = env.observe();
          const int index =
              (step.category == NavCategory::kStop || step.category == NavCategory::kMoveForward)
                  ? ++distance_index
                  : i;
          RecordedFrame frame;
          frame.category = step.category;
          frame.view = view;
          frame.record.image_file_name =
              frame_file_name(step.category, target, view.distance_m, index);
          frame.record.instruction = task.instruction;
          frame.record.output =
              sim::to_json(sim::nav::label_command(step.category, view, options.env.stop_radius_m));
          write_png(images / frame.record.image_file_name, obs.images.at("front"));
          frames.push_back(std::move(frame));
          placed = true;
        }
        if (!placed) {
          throw Error(ErrorCategory::kInternal, "could not place a '" + to_string(step.category) +
                                                    "' frame for " + target + " in 200 attempts");
        }
        if (options.progress) options.progress(static_cast<int>(frames.size()), total);
      }
    }
  }
  std::vector<data::FrameRecord> records;
  records.reserve(frames.size());
  for (const auto& f : frames) records.push_back(f.record);
  data::write_frame_csv(dir / data::kFrameCsvName, records);
  return frames;
}

}  // namespace vla::collect
