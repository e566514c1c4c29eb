#include "vla/sim/worlds/nav/nav_layout.h"

#include "vla/core/error.h"

namespace vla::sim::nav {
namespace {

// Wall box between two points on an axis-aligned line.
Rect wall_x(double x0, double x1, double y, double t) {
  return Rect{(x0 + x1) / 2, y, (x1 - x0) / 2, t / 2};
}
Rect wall_y(double y0, double y1, double x, double t) {
  return Rect{x, (y0 + y1) / 2, t / 2, (y1 - y0) / 2};
}

Layout make_ward() {
  Layout l;
  const double t = l.wall_thickness;
  const double half_w = 8.0, half_h = 6.0, corridor = 1.1;
  l.outer = Rect{0, 0, half_w, half_h};
  l.corridor = Rect{0, 0, half_w, corridor};
  // Four rooms, two on each side of the corridor, split at x = 0.
  l.rooms = {
      {"ward_a", Rect{-4.0, (corridor + half_h) / 2, 4.0, (half_h - corridor) / 2}, true, -3.1,
       -1.9},
      {"ward_b", Rect{4.0, (corridor + half_h) / 2, 4.0, (half_h - corridor) / 2}, true, 1.9, 3.1},
      {"ward_c", Rect{-4.0, -(corridor + half_h) / 2, 4.0, (half_h - corridor) / 2}, false, -3.1,
       -1.9},
      {"ward_d", Rect{4.0, -(corridor + half_h) / 2, 4.0, (half_h - corridor) / 2}, false, 1.9,
       3.1},
  };
  // Outer walls (extended by t so the corners close).
  l.walls.push_back(wall_x(-half_w - t, half_w + t, half_h + t / 2, t));
  l.walls.push_back(wall_x(-half_w - t, half_w + t, -half_h - t / 2, t));
  l.walls.push_back(wall_y(-half_h, half_h, -half_w - t / 2, t));
  l.walls.push_back(wall_y(-half_h, half_h, half_w + t / 2, t));
  // Walls between the rooms.
  l.walls.push_back(wall_y(corridor, half_h, 0.0, t));
  l.walls.push_back(wall_y(-half_h, -corridor, 0.0, t));
  // Corridor walls with one door per room.
  for (double side : {1.0, -1.0}) {
    const double y = side * (corridor + t / 2);
    l.walls.push_back(wall_x(-half_w, -3.1, y, t));
    l.walls.push_back(wall_x(-1.9, 1.9, y, t));
    l.walls.push_back(wall_x(3.1, half_w, y, t));
  }
  return l;
}

}  // namespace

const Layout& ward_layout() {
  static const Layout layout = make_ward();
  return layout;
}

const std::vector<FurnitureSpec>& furniture_pool() {
  static const std::vector<FurnitureSpec> pool = {
      {"bed_0", FurnitureKind::kBed, 1.0, 0.47},
      {"bed_1", FurnitureKind::kBed, 1.0, 0.47},
      {"cabinet_0", FurnitureKind::kCabinet, 0.3, 0.23},
      {"cabinet_1", FurnitureKind::kCabinet, 0.3, 0.23},
      {"chair_0", FurnitureKind::kChair, 0.24, 0.24},
      {"chair_1", FurnitureKind::kChair, 0.24, 0.24},
      {"chair_2", FurnitureKind::kChair, 0.24, 0.24},
      {"table_0", FurnitureKind::kTable, 0.25, 0.22},
      {"table_1", FurnitureKind::kTable, 0.25, 0.22},
  };
  return pool;
}

const std::vector<TargetSpec>& target_specs() {
  static const std::vector<TargetSpec> specs = {
      {"ball", "ball", "soccer ball", TargetShape::kCircle, 0.11, 0, 0, 0.11, 0.22},
      {"medkit", "medkit", "medical kit", TargetShape::kBox, 0, 0.2, 0.09, 0.14, 0.30},
      {"trash_bin", "trash_bin", "trash bin", TargetShape::kCircle, 0.21, 0, 0, 0.28, 0.58},
  };
  return specs;
}

const TargetSpec& target_spec(const std::string& name) {
  for (const auto& spec : target_specs()) {
    if (spec.name == name) return spec;
  }
  throw_invalid_argument("unknown nav target '" + name + "'; known: ball, medkit, trash_bin");
}

}  // namespace vla::sim::nav
