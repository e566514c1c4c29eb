// Scripted experts for the `nav` world, using privileged geometry (TargetView).
//
// label_command() is seed 001's labelling rule, used both for the frame dataset's `output`
// column and for the closed-loop JSON expert:
//   not visible → rotate 30° counter-clockwise;  left part → rotate 10° CCW;
//   right part → rotate 10° clockwise;  centred → move (distance − 0.41 m), 0.0 at or under 0.41.
// twist_expert() is a smooth continuous controller for the twist interface.
#pragma once

#include "vla/core/json_command.h"
#include "vla/sim/drive_controller.h"
#include "vla/sim/worlds/nav/nav_env.h"

namespace vla::sim::nav {

JsonCommand label_command(NavCategory category, const TargetView& view, double stop_radius_m);

// label_command() of the left-right mirror image of the same view (training augmentation): the
// 10° turns toward a target in the left / right part swap direction; the search turn stays
// counter-clockwise (the rule's fixed search direction: nothing is in view, mirrored or not);
// moves and stops are unchanged.
JsonCommand mirrored_label(const JsonCommand& label);

// The closed-loop JSON expert's next command for the env's current state.
JsonCommand json_expert(const NavEnv& env);

// The continuous expert's twist for the env's current state: search by turning left while the
// goal is not visible, else steer to it and slow down toward the stop radius.
Twist twist_expert(const NavEnv& env);

}  // namespace vla::sim::nav
