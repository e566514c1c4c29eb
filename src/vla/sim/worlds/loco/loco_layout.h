// One loco episode's room: where the robot starts and where the props of its task stand, drawn
// from the episode seed. The three tasks are the seed's suites scaled to this robot:
// bag packing (grasp the bag on the shelf, sidestep, squat, place it in the container),
// box loading (squat, grasp the box on the floor, rise, turn, place it on the cart) and
// cart pushing (grab the cart's handle, push it along a heading, stop at the mark).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vla::sim::loco {

// The shelf's top and the cart deck's top above the floor (m): the robot's hands reach the
// shelf standing and the floor squatting and leaning; the deck is at hip height.
constexpr double kShelfTopM = 0.34;
constexpr double kCartDeckTopM = 0.32;

enum class LocoTask { kBagPacking, kBoxLoading, kCartPushing };

// "bag_packing", "box_loading", "cart_pushing".
const std::vector<std::string>& task_names();
std::string to_string(LocoTask task);
// Throws vla::Error (invalid argument) listing the task names.
LocoTask parse_task(const std::string& name);

enum class PropKind { kBox, kBag, kCart, kShelf, kContainer, kMark };

struct Prop {
  std::string name;  // body and geom prefix in the model: "box", "bag", "cart", ...
  PropKind kind = PropKind::kBox;
  double x = 0.0, y = 0.0, yaw = 0.0;  // floor position (m) and heading (rad)
  std::array<double, 3> half{};        // half extents (m); the cart: its platform
  std::array<double, 3> rgb{0.6, 0.6, 0.6};
  bool movable = false;  // a free body (box, bag, cart), else fixed to the room
};

struct LocoScene {
  LocoTask task = LocoTask::kBagPacking;
  double room_half_x = 3.0, room_half_y = 3.0;
  double robot_x = 0.0, robot_y = 0.0, robot_yaw = 0.0;
  std::vector<Prop> props;
  // Cart pushing: where the cart must stop and the heading it must keep (rad).
  double mark_x = 0.0, mark_y = 0.0, push_heading = 0.0;
  // Bag packing: the sidestep the container asks for (m, + = robot's left).
  double sidestep_m = 0.0;

  const Prop& prop(const std::string& name) const;  // throws vla::Error naming the props
};

LocoScene make_scene(LocoTask task, std::uint64_t seed);

}  // namespace vla::sim::loco
