// Success detectors of the tabletop world, one per TaskStep verb, on plain object states (so
// they can be tested without the physics and read by anyone who wants to know what counts).
//
//   pick_place: the object's centre is inside the container's inner footprint (bin: square minus
//               the walls, bowl: circle minus the wall) and above its floor, its bottom below the
//               rim, and the gripper does not touch the object (it was let go);
//   stack:      the object rests on the target: its bottom within 1.5 cm of the target's top,
//               its centre within 0.6 × the target's half size horizontally, not touched;
//   push:       the object moved at least 0.7 × push_m along push_dir from where it started;
//   stay:       judged by the env (no joint moved more than the tolerance all episode).
#pragma once

#include <array>

#include "vla/sim/worlds/tabletop/tabletop_scene.h"

namespace vla::sim::tabletop {

struct ObjectState {
  const TabletopObject* spec = nullptr;                  // sizes and kind
  std::array<double, 3> pos{};                           // centre now (world, m)
  std::array<double, 9> mat{1, 0, 0, 0, 1, 0, 0, 0, 1};  // orientation now (row-major)
  std::array<double, 3> start{};                         // centre at reset
  bool touched_by_gripper = false;
};

bool is_inside(const ObjectState& object, const ObjectState& container);
bool is_stacked(const ObjectState& object, const ObjectState& base);
bool is_pushed(const ObjectState& object, const std::array<double, 2>& dir, double push_m);

// The fraction of push_m an object must travel.
inline constexpr double kPushFraction = 0.7;

}  // namespace vla::sim::tabletop
