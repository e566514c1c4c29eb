// The tabletop world's fixed geometry and its per-episode scene sampler, as plain data (no
// MuJoCo), so the MJCF, the expert, the detectors and the language side read one description.
//
// Frame: world z up, the table top at z = 0, the arm's base at the origin facing +x. The arm is
// a 6-DoF desktop arm (pan, shoulder, elbow, forearm roll, wrist pitch, tool roll) with a
// parallel two-finger gripper; see docs/tabletop.md for the dimensions.
//
// sample_scene(seed) always holds one bin, one bowl, one tape roll, one sponge, 2..4 cubes and
// 1..3 cylinders (the extra cubes/cylinders are the distractors), at least two cube colours
// distinct, every object fully inside the arm's workspace and apart from the others.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vla/sim/worlds/tabletop/tabletop_scene.h"

namespace vla::sim::tabletop {

struct NamedColor {
  const char* name;
  std::array<double, 3> rgb;
};
// The colour words objects can have (every name in TabletopObject::color).
const std::vector<NamedColor>& palette();

// Arm geometry (metres, radians). Joint i rotates about the axis in kJointAxes (link frame).
inline constexpr int kArmJoints = 6;
struct ArmSpec {
  double base_height = 0.05;     // pan joint above the table
  double shoulder_height = 0.1;  // shoulder pitch joint above the table
  double upper_arm = 0.27;       // shoulder → elbow
  double forearm_a = 0.13;       // elbow → forearm roll
  double forearm_b = 0.14;       // forearm roll → wrist pitch
  double wrist = 0.04;           // wrist pitch → tool roll
  double tcp = 0.095;            // tool roll → grasp point (1.5 cm above the fingertips)
  double finger_length = 0.06;
  double max_opening = 0.08;  // finger gap fully open
  std::array<double, kArmJoints> lower = {-2.9, -1.9, -2.4, -2.9, -2.0, -3.05};
  std::array<double, kArmJoints> upper = {2.9, 1.9, 2.4, 2.9, 2.0, 3.05};
  // Home: grasp point about (0.25, 0, 0.25), tool pointing down (the env refines it by IK).
  std::array<double, kArmJoints> home = {0.0, -0.05, 1.5, 0.0, 1.7, 0.0};
  std::array<const char*, kArmJoints> names = {"shoulder_pan", "shoulder_lift", "elbow",
                                               "forearm_roll", "wrist_pitch",   "tool_roll"};
};
const ArmSpec& arm_spec();

// Region object centres are placed in, reachable with a top-down grasp: an annular sector in
// front of the base (distance from the base axis, bearing from +x).
struct ReachRegion {
  double r0 = 0.2, r1 = 0.46;
  double max_bearing = 1.1;
  bool contains(double x, double y, double margin = 0.0) const;
};
const ReachRegion& reach_region();

// Table top extent (its top face is z = 0).
inline constexpr double kTableX0 = -0.2, kTableX1 = 0.7, kTableY0 = -0.5, kTableY1 = 0.5;
// Containers: the bin is a square box open at the top, the bowl a round dish.
inline constexpr double kBinOuter = 0.16, kBinHeight = 0.075, kBinWall = 0.008;
inline constexpr double kBowlDiameter = 0.13, kBowlHeight = 0.045, kBowlWall = 0.006;

// Radius of the object's footprint (for spacing and reach).
double footprint_radius(const TabletopObject& object);
// A sponge is a flat box: size_m long, this wide (its grasp width), height_m thick.
double sponge_width(const TabletopObject& sponge);

// The episode's scene from `seed` (deterministic). Positions are object centres at rest.
TabletopScene sample_scene(std::uint64_t seed);

// The scene with only `graspables` of its graspable objects (chosen by `seed`), the containers
// and every kept object where sample_scene put them; 0, or at least the scene's count, keeps
// all. A sparse scene is a curriculum and a probe: with one graspable object a policy needs no
// language to know what to pick. Throws vla::Error (invalid argument) for a negative count.
TabletopScene keep_graspables(TabletopScene scene, int graspables, std::uint64_t seed);

}  // namespace vla::sim::tabletop
