#include "vla/sim/worlds/loco/loco_layout.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vla/core/error.h"
#include "vla/core/rng.h"

namespace vla::sim::loco {
namespace {

std::array<double, 3> colour(Rng& rng, std::array<double, 3> base) {
  for (double& c : base) c = std::clamp(c + rng.uniform(-0.06, 0.06), 0.0, 1.0);
  return base;
}

Prop cart(Rng& rng, double x, double y, double yaw) {
  Prop p{"cart", PropKind::kCart, x, y, yaw, {0.25, 0.2, 0.02}, {}, true};
  p.rgb = colour(rng, {0.25, 0.45, 0.75});
  return p;
}

void bag_packing(LocoScene& s, Rng& rng) {
  const double shelf_x = rng.uniform(0.55, 0.62);
  s.props.push_back({"shelf",
                     PropKind::kShelf,
                     shelf_x,
                     0.0,
                     0.0,
                     {0.14, 0.3, kShelfTopM / 2},
                     colour(rng, {0.55, 0.42, 0.3}),
                     false});
  Prop bag{"bag",
           PropKind::kBag,
           shelf_x - 0.06,
           rng.uniform(-0.05, 0.05),
           0.0,
           {0.05, 0.11, 0.07},
           colour(rng, {0.8, 0.3, 0.25}),
           true};
  s.props.push_back(bag);
  s.sidestep_m = (rng.bernoulli(0.5) ? 1.0 : -1.0) * rng.uniform(0.5, 0.65);
  s.props.push_back({"container",
                     PropKind::kContainer,
                     0.5,
                     s.sidestep_m,
                     0.0,
                     {0.17, 0.17, 0.07},
                     colour(rng, {0.35, 0.6, 0.35}),
                     false});
}

void box_loading(LocoScene& s, Rng& rng) {
  s.props.push_back({"box",
                     PropKind::kBox,
                     rng.uniform(0.45, 0.52),
                     rng.uniform(-0.04, 0.04),
                     0.0,
                     {0.07, 0.09, 0.07},
                     colour(rng, {0.75, 0.62, 0.4}),
                     true});
  const double side = rng.bernoulli(0.5) ? 1.0 : -1.0;
  s.props.push_back(cart(rng, rng.uniform(-0.05, 0.05), side * rng.uniform(0.75, 0.85),
                         side * std::numbers::pi / 2));
}

void cart_pushing(LocoScene& s, Rng& rng) {
  s.robot_x = -1.8;
  s.push_heading = rng.uniform(-0.3, 0.3);
  // The cart just ahead with its handle (the -x end) towards the robot.
  s.props.push_back(cart(rng, s.robot_x + 0.75, s.robot_y, 0.0));
  const double run = rng.uniform(1.4, 2.0);
  s.mark_x = s.robot_x + 0.75 + run * std::cos(s.push_heading);
  s.mark_y = s.robot_y + run * std::sin(s.push_heading);
  s.props.push_back({"mark",
                     PropKind::kMark,
                     s.mark_x,
                     s.mark_y,
                     s.push_heading,
                     {0.15, 0.15, 0.002},
                     {0.95, 0.85, 0.1},
                     false});
}

}  // namespace

const std::vector<std::string>& task_names() {
  static const std::vector<std::string> names = {"bag_packing", "box_loading", "cart_pushing"};
  return names;
}

std::string to_string(LocoTask task) {
  return task_names()[static_cast<std::size_t>(task)];
}

LocoTask parse_task(const std::string& name) {
  const auto& names = task_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<LocoTask>(i);
  }
  throw_invalid_argument("unknown loco task '" + name +
                         "'; known: bag_packing, box_loading, cart_pushing");
}

const Prop& LocoScene::prop(const std::string& name) const {
  std::string known;
  for (const Prop& p : props) {
    if (p.name == name) return p;
    known += (known.empty() ? "" : ", ") + p.name;
  }
  throw_invalid_argument("this loco scene has no prop '" + name + "' (it has: " + known + ")");
}

LocoScene make_scene(LocoTask task, std::uint64_t seed) {
  Rng rng(mix_seed(seed, 41));
  LocoScene s;
  s.task = task;
  s.robot_x = rng.uniform(-0.05, 0.05);
  s.robot_y = rng.uniform(-0.05, 0.05);
  s.robot_yaw = rng.uniform(-0.05, 0.05);
  switch (task) {
    case LocoTask::kBagPacking:
      bag_packing(s, rng);
      break;
    case LocoTask::kBoxLoading:
      box_loading(s, rng);
      break;
    case LocoTask::kCartPushing:
      cart_pushing(s, rng);
      break;
  }
  return s;
}

}  // namespace vla::sim::loco
