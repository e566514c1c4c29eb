// The tabletop world's symbolic scene and task: what is on the table and what to do with it.
//
// This is the contract between the physical world (tabletop_env, the scripted expert, success
// detectors) and the language side (instruction generators, paraphrases, annotations). The
// world samples a TabletopScene from a seed, the language side turns a scene into a TabletopTask
// with an instruction, the expert executes the task's steps and the detectors judge them. Both
// sides read poses from here, so the language side never touches MuJoCo.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace vla::sim::tabletop {

// Object kinds. Graspable: cube, cylinder, tape (a tape roll), sponge. Containers: bin, bowl.
inline constexpr const char* kCube = "cube";
inline constexpr const char* kCylinder = "cylinder";
inline constexpr const char* kTape = "tape";
inline constexpr const char* kSponge = "sponge";
inline constexpr const char* kBin = "bin";
inline constexpr const char* kBowl = "bowl";

struct TabletopObject {
  std::string name;   // unique MuJoCo body name, e.g. "cube_0", "bin"
  std::string kind;   // one of the kinds above
  std::string color;  // "red", "green", "blue", "yellow", "orange", "purple", "white", "black"
  std::array<double, 3> rgb = {0.5, 0.5, 0.5};  // colour in [0, 1], as rendered
  double size_m = 0.04;  // cube edge, cylinder/tape/bowl/bin diameter (metres)
  double height_m = 0.04;
  std::array<double, 3> position = {0, 0, 0};  // world frame, metres; z up, table top at z = 0
  double yaw_rad = 0.0;
  bool graspable() const { return kind != kBin && kind != kBowl; }
};

// One episode's scene. The robot base sits at the origin facing +x; "left" is +y from the
// robot's point of view and "in front of" means smaller x (closer to the robot).
// (Physical side: "left" = +y is the robot's left. The front camera faces the robot, so +y
// shows on the RIGHT of its image; the overhead image has +x up and +y on the left.)
struct TabletopScene {
  std::vector<TabletopObject> objects;
  int index_of(const std::string& name) const {
    for (std::size_t i = 0; i < objects.size(); ++i) {
      if (objects[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
};

// One primitive the expert can execute and a detector can judge.
//   pick_place: move `object` into container `target` (bin or bowl);
//   stack:      put `object` on top of graspable `target`;
//   push:       slide `object` (any object, e.g. the bowl) by `push_m` along +x/+y (`push_dir`);
//   stay:       do nothing for the whole episode (negative bell episodes).
struct TaskStep {
  std::string verb;    // "pick_place" | "stack" | "push" | "stay"
  std::string object;  // TabletopObject::name ("" for stay)
  std::string target;  // TabletopObject::name for pick_place/stack, "" otherwise
  std::array<double, 2> push_dir = {1.0, 0.0};
  double push_m = 0.08;
};

// A task family names how the instruction refers to objects: "pick_place" (colour + kind),
// "attribute" ("the biggest cylinder", "the block that is not blue"), "relational" ("the cube
// left of the bowl"), "two_step" (two steps joined by "then"), "context" (seed 002's
// context-style request: "I spilled something, hand me something to clean it"), "bell" (seed
// 003: act only if the bell rings).
struct TabletopTask {
  std::string family;
  std::vector<TaskStep> steps;  // executed in order; success = every step's detector holds
  std::string instruction;      // what the policy is told
  bool requires_bell = false;   // bell family: the steps run only after a bell rings
};

}  // namespace vla::sim::tabletop
