// The hospital ward of the `nav` world as plain geometry (metres, world frame, z up): walls,
// rooms with doors onto a corridor, the furniture pool and the three targets. The MJCF
// (nav_model.cpp) and the top-down map (top_down_map.cpp) are both drawn from this one
// description, so they cannot disagree.
#pragma once

#include <string>
#include <vector>

namespace vla::sim::nav {

// Axis-aligned rectangle: centre and half extents.
struct Rect {
  double cx = 0.0, cy = 0.0, hx = 0.0, hy = 0.0;
  double x0() const { return cx - hx; }
  double x1() const { return cx + hx; }
  double y0() const { return cy - hy; }
  double y1() const { return cy + hy; }
  bool contains(double x, double y) const {
    return x >= x0() && x <= x1() && y >= y0() && y <= y1();
  }
};

struct Room {
  std::string name;
  Rect bounds;      // inside faces of the walls
  bool door_south;  // the door wall faces the corridor: south (y0) or north (y1)
  double door_x0, door_x1;
};

struct Layout {
  Rect outer;  // the whole ward, inside faces of the outer walls
  Rect corridor;
  std::vector<Rect> walls;  // wall boxes (footprints); all share wall_height
  std::vector<Room> rooms;
  double wall_height = 2.8;
  double wall_thickness = 0.12;
  double furniture_band = 1.15;  // furniture stands within this distance of a room's walls
};

const Layout& ward_layout();

enum class FurnitureKind { kBed, kCabinet, kChair, kTable };

struct FurnitureSpec {
  std::string name;  // body name in the MJCF
  FurnitureKind kind;
  double half_length;  // along its local x (parallel to the wall it stands against)
  double half_depth;   // along its local y
};

const std::vector<FurnitureSpec>& furniture_pool();

enum class TargetShape { kCircle, kBox };

struct TargetSpec {
  std::string name;     // task target name: "ball", "medkit", "trash_bin"
  std::string label;    // as written in file names, the same as name
  std::string display;  // "soccer ball", "medical kit", "trash bin"
  TargetShape shape;
  double radius;          // kCircle footprint radius
  double half_x, half_y;  // kBox footprint half extents (local frame)
  double centre_z;        // height of the visual centre above the floor
  double height;
};

const std::vector<TargetSpec>& target_specs();
// Throws vla::Error (invalid argument) listing the known targets.
const TargetSpec& target_spec(const std::string& name);

}  // namespace vla::sim::nav
