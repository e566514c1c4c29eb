// Per-subgoal scoring of a loco episode, like the seed's task scores: each task is a list of
// subgoals in order; a subgoal, once reached, stays reached (latched), except the ones that
// describe the final state (placed, stopped on the mark), which are judged as things are now.
// The task score is the fraction reached; success is all of them.
//
//  bag packing:  grasp (the bag lifted 4 cm off the shelf), sidestep (after the grasp, the base
//                moved 80% of the way sideways to the container), squat (after the grasp, the
//                base at or below 0.30 m), place (the bag at rest inside the container)
//  box loading:  squat (base at or below 0.29 m), grasp (box lifted 5 cm), rise (holding it,
//                base back at 0.33 m or above), turn (holding it, 60° from the start heading),
//                place (the box at rest on the cart's deck)
//  cart pushing: grab (both grippers closed within 8 cm of the handle), push (the cart 1 m
//                along the heading), heading (the cart within 10° of the heading), stop (the
//                cart at rest within 15 cm of the mark)
#pragma once

#include <mujoco/mujoco.h>

#include <string>
#include <vector>

#include "vla/sim/world.h"
#include "vla/sim/worlds/loco/loco_body.h"
#include "vla/sim/worlds/loco/loco_layout.h"

namespace vla::sim::loco {

class TaskProgress {
 public:
  TaskProgress(const mjModel* model, const LocoScene& scene);
  // After every control step.
  void update(const mjData* d, const LocoBody& body);
  const std::vector<Subgoal>& subgoals() const { return subgoals_; }
  double score() const;  // fraction of subgoals done
  bool success() const;

 private:
  void bag(const mjData* d, const BaseState& b);
  void box(const mjData* d, const BaseState& b);
  void cart(const mjData* d, const LocoBody& body);
  void mark(std::size_t i, bool done, double value);

  const mjModel* model_;
  LocoScene scene_;
  std::vector<Subgoal> subgoals_;
  int item_body_ = -1, cart_body_ = -1;
  int item_qvel_ = -1, cart_qvel_ = -1;
  int handle_geom_ = -1, left_grip_ = -1, right_grip_ = -1;
  double start_x_ = 0, start_y_ = 0, start_yaw_ = 0;
  bool started_ = false;
};

}  // namespace vla::sim::loco
