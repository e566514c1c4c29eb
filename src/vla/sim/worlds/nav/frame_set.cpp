#include "vla/sim/worlds/nav/frame_set.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/env_settings.h"
#include "vla/sim/worlds/nav/instructions.h"
#include "vla/sim/worlds/nav/nav_env.h"
#include "vla/sim/worlds/nav/nav_expert.h"
#include "vla/sim/worlds/nav/nav_options.h"

namespace vla::sim::nav {
namespace {

constexpr NavCategory kPlanOrder[] = {NavCategory::kNoTarget, NavCategory::kStop,
                                      NavCategory::kMoveForward, NavCategory::kRotateLeft,
                                      NavCategory::kRotateRight};

// Bearing range (degrees, CCW positive) and camera distance range that aim at one category.
struct Aim {
  double bearing_lo, bearing_hi, distance_lo, distance_hi;
};

Aim aim_for(NavCategory category, const NavConfig& c, double rotate_from_m) {
  const double half_fov =
      std::atan(std::tan(c.fovy_deg * std::numbers::pi / 360.0) * c.image_width / c.image_height) *
      180.0 / std::numbers::pi;
  const double half_band =
      std::atan(c.centre_band * std::tan(half_fov * std::numbers::pi / 180.0)) * 180 /
      std::numbers::pi;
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

int count_of(const FrameCounts& c, NavCategory category) {
  switch (category) {
    case NavCategory::kNoTarget:
      return c.no_target;
    case NavCategory::kStop:
      return c.stop;
    case NavCategory::kMoveForward:
      return c.move_forward;
    case NavCategory::kRotateLeft:
      return c.rotate_left;
    case NavCategory::kRotateRight:
      return c.rotate_right;
  }
  return 0;
}

FrameCounts counts_from(const FrameSetOptions& o, std::size_t targets) {
  if (o.frames < 0) throw_invalid_argument("frames: the size must be >= 0");
  if (o.counts.empty()) {
    return o.frames > 0 ? FrameCounts::proportional(o.frames / static_cast<int>(targets))
                        : FrameCounts{};
  }
  FrameCounts c{0, 0, 0, 0, 0};
  for (const auto& [name, n] : o.counts) {
    if (n < 0) throw_invalid_argument("frames: the count of '" + name + "' must be >= 0");
    if (name == "no_target") {
      c.no_target = n;
    } else if (name == "stop") {
      c.stop = n;
    } else if (name == "move_forward") {
      c.move_forward = n;
    } else if (name == "rotate_left") {
      c.rotate_left = n;
    } else if (name == "rotate_right") {
      c.rotate_right = n;
    } else {
      throw_invalid_argument("frames: unknown nav label category '" + name +
                             "'; known: no_target, stop, move_forward, rotate_left, rotate_right");
    }
  }
  return c;
}

class NavFrameSet : public FrameSet {
 public:
  explicit NavFrameSet(const FrameSetOptions& o)
      : config_(nav_config(o.env)),
        targets_(o.targets.empty() ? std::vector<std::string>{"trash_bin", "ball", "medkit"}
                                   : o.targets),
        counts_(counts_from(o, targets_.size())),
        seed_(o.seed),
        split_(o.held_out_instructions ? InstructionSplit::kHeldOut : InstructionSplit::kTrain) {
    apply_env_settings("nav", o.settings, {{"rotate_from_m", &rotate_from_m_, nullptr}});
    if (!(rotate_from_m_ >= kMinRotateFromM && rotate_from_m_ <= kMaxRotateFromM)) {
      std::ostringstream m;  // shortest form of the bounds: [0.2, 3.5]
      m << "frames: the rotate frames' nearest distance must be in [" << kMinRotateFromM << ", "
        << kMaxRotateFromM << "] m, got " << std::to_string(rotate_from_m_);
      throw Error(ErrorCategory::kInvalidArgument, m.str());
    }
    for (const auto& t : targets_) target_spec(t);  // throws naming an unknown target
  }

  int size() const override { return counts_.total() * static_cast<int>(targets_.size()); }

  void generate(const std::function<void(StillFrame)>& emit) override {
    NavEnv env(config_);
    for (std::size_t t = 0; t < targets_.size(); ++t) {
      const std::string& target = targets_[t];
      int distance_index = 0;  // stop and move share the "<d>_from_<target>_<i>" pattern
      for (const NavCategory category : kPlanOrder) {
        const Aim aim = aim_for(category, config_, rotate_from_m_);
        for (int i = 1; i <= count_of(counts_, category); ++i) {
          const std::uint64_t frame_seed =
              mix_seed(mix_seed(mix_seed(seed_, t), static_cast<std::uint64_t>(category)), i);
          if (!place(env, target, category, aim, frame_seed, i, distance_index, emit)) {
            throw Error(ErrorCategory::kInternal, "could not place a '" + to_string(category) +
                                                      "' frame for " + target + " in 200 attempts");
          }
        }
      }
    }
  }

 private:
  // Up to 200 placements of one frame; emits the first whose rendered view has the category.
  bool place(NavEnv& env, const std::string& target, NavCategory category, const Aim& aim,
             std::uint64_t frame_seed, int i, int& distance_index,
             const std::function<void(StillFrame)>& emit) const {
    for (std::uint64_t attempt = 0; attempt < 200; ++attempt) {
      Rng rng(mix_seed(frame_seed, attempt));
      TaskSpec task;
      task.target = target;
      task.instruction = sample_instruction(target, split_, frame_seed);
      env.reset(mix_seed(frame_seed, 1000 + attempt), task);
      // Half of the no-target frames keep the episode's random start pose (natural views);
      // every other frame is aimed at the goal by geometry.
      const bool keep_start = category == NavCategory::kNoTarget && rng.bernoulli(0.5);
      if (!keep_start) {
        const PlacedObject* goal = nullptr;
        for (const auto& o : env.objects()) {
          if (o.name == target) goal = &o;
        }
        const double distance = rng.uniform(aim.distance_lo, aim.distance_hi);
        double bearing = rng.uniform(aim.bearing_lo, aim.bearing_hi) * std::numbers::pi / 180.0;
        if (category == NavCategory::kNoTarget && rng.bernoulli(0.5)) bearing = -bearing;
        const double around = rng.uniform(-std::numbers::pi, std::numbers::pi);
        const double reach = (goal->circle ? goal->half_x : goal->half_y) + distance + kCameraAhead;
        const double x = goal->x + reach * std::cos(around), y = goal->y + reach * std::sin(around);
        const double yaw = std::atan2(goal->y - y, goal->x - x) - bearing;
        if (!env.place_robot(Pose2{x, y, wrap_angle(yaw)})) continue;
      }
      const TargetView view = env.goal_view();
      if (env.category(view) != category) continue;  // the camera decides the label
      const Observation obs = env.observe();
      const int index = (category == NavCategory::kStop || category == NavCategory::kMoveForward)
                            ? ++distance_index
                            : i;
      StillFrame frame;
      frame.file_name = frame_file_name(category, target, view.distance_m, index);
      frame.instruction = task.instruction;
      frame.label = label_command(category, view, config_.stop_radius_m).to_json_text();
      frame.image = obs.images.at("front");
      frame.facts = {{"category", to_string(category)},
                     {"distance_m", view.distance_m},
                     {"bearing_rad", view.bearing_rad},
                     {"visible", view.visible}};
      emit(std::move(frame));
      return true;
    }
    return false;
  }

  NavConfig config_;
  std::vector<std::string> targets_;
  FrameCounts counts_;
  std::uint64_t seed_;
  InstructionSplit split_;
  double rotate_from_m_ = kDefaultRotateFromM;
};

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

std::unique_ptr<FrameSet> make_frame_set(const FrameSetOptions& options) {
  return std::make_unique<NavFrameSet>(options);
}

}  // namespace vla::sim::nav
