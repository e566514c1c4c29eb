#include "vla/sim/worlds/tabletop/tabletop_success.h"

#include <cmath>

#include "vla/sim/worlds/tabletop/tabletop_layout.h"

namespace vla::sim::tabletop {

bool is_inside(const ObjectState& object, const ObjectState& container) {
  if (object.touched_by_gripper) return false;
  const TabletopObject& c = *container.spec;
  const double dx = object.pos[0] - container.pos[0], dy = object.pos[1] - container.pos[1];
  // Into the container's frame (its x axis is the first column of its rotation).
  const double lx = container.mat[0] * dx + container.mat[3] * dy;
  const double ly = container.mat[1] * dx + container.mat[4] * dy;
  const double floor = container.pos[2] - c.height_m / 2;
  const double rim = container.pos[2] + c.height_m / 2;
  // Its bottom is below the rim (it may lie on something already inside).
  if (object.pos[2] < floor || object.pos[2] - object.spec->height_m / 2 > rim) return false;
  if (c.kind == kBin) {
    const double inner = c.size_m / 2 - kBinWall;
    return std::abs(lx) < inner && std::abs(ly) < inner;
  }
  if (c.kind == kBowl) return std::hypot(lx, ly) < c.size_m / 2 - kBowlWall;
  return false;
}

bool is_stacked(const ObjectState& object, const ObjectState& base) {
  if (object.touched_by_gripper) return false;
  const TabletopObject& o = *object.spec;
  const TabletopObject& b = *base.spec;
  const double bottom = object.pos[2] - o.height_m / 2;
  const double top = base.pos[2] + b.height_m / 2;
  const double horizontal = std::hypot(object.pos[0] - base.pos[0], object.pos[1] - base.pos[1]);
  return std::abs(bottom - top) < 0.015 && horizontal < 0.6 * b.size_m / 2 + 0.005;
}

bool is_pushed(const ObjectState& object, const std::array<double, 2>& dir, double push_m) {
  const double n = std::hypot(dir[0], dir[1]);
  if (!(n > 0)) return false;
  const double along =
      ((object.pos[0] - object.start[0]) * dir[0] + (object.pos[1] - object.start[1]) * dir[1]) / n;
  return along >= kPushFraction * push_m;
}

}  // namespace vla::sim::tabletop
