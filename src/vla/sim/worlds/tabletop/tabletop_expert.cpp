#include "vla/sim/worlds/tabletop/tabletop_expert.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vla/sim/worlds/tabletop/tabletop_layout.h"

namespace vla::sim::tabletop {
namespace {

constexpr double kMinGraspZ = 0.019;  // fingertips 4 mm above the table
constexpr double kApproachClearance = 0.07;

double min_jerk(double t) {
  return t * t * t * (10 - 15 * t + 6 * t * t);
}

double object_yaw(const ObjectState& o) {
  return std::atan2(o.mat[3], o.mat[0]);
}

// The closing direction for a top-down grasp: across a pair of faces, nearest the direction the
// fingers close with no tool roll (bearing + π/2), modulo π (the gripper is symmetric).
double grasp_yaw(const ObjectState& o) {
  const double natural = std::atan2(o.pos[1], o.pos[0]) + std::numbers::pi / 2;
  const std::string& kind = o.spec->kind;
  if (kind != kCube && kind != kSponge) return natural;
  const double base = object_yaw(o) + (kind == kSponge ? std::numbers::pi / 2 : 0.0);
  const double period = kind == kCube ? std::numbers::pi / 2 : std::numbers::pi;
  double best = natural, best_gap = 1e9;
  for (int k = -4; k <= 4; ++k) {
    const double c = base + k * period;
    const double gap = std::abs(std::remainder(c - natural, std::numbers::pi));
    if (gap < best_gap) {
      best_gap = gap;
      best = natural + std::remainder(c - natural, std::numbers::pi);
    }
  }
  return best;
}

// Width between the fingers when holding the object.
double grasp_width(const TabletopObject& o) {
  return o.kind == kSponge ? sponge_width(o) : o.size_m;
}

}  // namespace

std::vector<double> ExpertAction::joint_position() const {
  std::vector<double> v(target.begin(), target.end());
  v.push_back(gripper);
  return v;
}

TabletopExpert::TabletopExpert(const ExpertOptions& options) : options_(options) {}

void TabletopExpert::reset(const TabletopEnv& env) {
  const bool bell = env.tabletop_task().requires_bell;
  steps_ = bell && !options_.wait_for_bell ? env.tabletop_task().steps : env.active_steps();
  phases_.clear();
  for (std::size_t s = 0; s < steps_.size(); ++s) plan_step(s, phases_.size());
  // Bell episodes: wait for the bell first (negatives hold still through their single stay).
  wait_until_s_ = -1.0;
  if (bell && options_.wait_for_bell && env.bell_episode()) {
    wait_until_s_ = env.bell_time_s() + options_.bell_reaction_s;
    phases_.insert(phases_.begin(), Phase{Move::kWait, 0});
  }
  phase_ = 0;
  phase_started_ = false;
  tick_ = 0;
  ticks_ = 1;
  last_goal_ = env.tcp_pose();
  from_ = to_ = last_goal_;
  seed_ = env.joint_positions();
  gripper_ = grip_from_ = grip_to_ =
      std::clamp(env.gripper_opening() / arm_spec().max_opening, 0.0, 1.0);
  attempts_ = 0;
  grasp_failures_ = 0;
  control_dt_ = 1.0 / env.control_hz();
}

void TabletopExpert::plan_step(std::size_t step, std::size_t at) {
  const std::string& verb = steps_[step].verb;
  std::vector<Phase> add;
  if (verb == "pick_place" || verb == "stack") {
    for (Move m : {Move::kApproach, Move::kDescend, Move::kClose, Move::kLift, Move::kCarry,
                   Move::kLower, Move::kOpen, Move::kRetreat}) {
      add.push_back({m, step});
    }
  } else if (verb == "push") {
    for (Move m : {Move::kPreshove, Move::kShoveDown, Move::kShove, Move::kShoveUp}) {
      add.push_back({m, step});
    }
  } else {
    add.push_back({Move::kWait, step});  // stay: hold still for good
  }
  phases_.insert(phases_.begin() + static_cast<std::ptrdiff_t>(at), add.begin(), add.end());
}

void TabletopExpert::plan_drop(std::size_t step_index, const TabletopEnv& env) {
  const TaskStep& step = steps_[step_index];
  const ObjectState t = env.object_state(step.target);
  const TabletopObject& held = *env.object_state(step.object).spec;
  drop_xy_ = {t.pos[0], t.pos[1]};
  drop_yaw_ = grasp_yaw_;
  if (t.spec->graspable()) return;  // a stack: over the base's centre
  // A container that holds (or will hold) two objects: each goes into its own half, so the
  // second is not set down on top of the first (two cubes do not fit the bowl otherwise). The
  // halves lie across the bearing, the axis the arm reaches most easily.
  double ux = 0.0, uy = 0.0;
  int inside = 0;
  for (const TabletopObject& other : env.scene().objects) {
    if (!other.graspable() || other.name == step.object) continue;
    const ObjectState o = env.object_state(other.name);
    if (std::hypot(o.pos[0] - t.pos[0], o.pos[1] - t.pos[1]) < t.spec->size_m / 2 &&
        o.pos[2] < t.pos[2] + t.spec->height_m / 2) {
      ux += t.pos[0] - o.pos[0];
      uy += t.pos[1] - o.pos[1];
      ++inside;
    }
  }
  bool later = false;
  for (std::size_t k = step_index + 1; k < steps_.size(); ++k) {
    later = later || (steps_[k].verb == "pick_place" && steps_[k].target == step.target);
  }
  const double bearing = std::atan2(t.pos[1], t.pos[0]);
  if (inside > 0 && std::hypot(ux, uy) > 1e-3) {
    const double n = std::hypot(ux, uy);
    ux /= n;
    uy /= n;
  } else if (inside > 0 || later) {
    ux = -std::sin(bearing);
    uy = std::cos(bearing);
  } else {
    return;  // alone: the centre
  }
  const double wall = t.spec->kind == kBin ? kBinWall : kBowlWall;
  const double slot = std::max(0.0, t.spec->size_m / 2 - wall - footprint_radius(held) - 0.005);
  drop_xy_ = {t.pos[0] + slot * ux, t.pos[1] + slot * uy};
  // Faces parallel to the split (a cube modulo 90°, a sponge modulo 180°) pack side by side.
  const double along = std::atan2(uy, ux);
  if (held.kind == kCube) drop_yaw_ += std::remainder(along - grasp_yaw_, std::numbers::pi / 2);
  if (held.kind == kSponge) drop_yaw_ += std::remainder(along - grasp_yaw_, std::numbers::pi);
}

Pose TabletopExpert::goal_for(const Phase& phase, const TabletopEnv& env) {
  const TaskStep& step = steps_[phase.step];
  Pose goal = last_goal_;
  auto object = [&] { return env.object_state(step.object); };
  switch (phase.move) {
    case Move::kWait:
    case Move::kClose:
    case Move::kOpen:
      break;
    case Move::kApproach: {
      const ObjectState o = object();
      grasp_yaw_ = grasp_yaw(o);
      goal.pos = {o.pos[0], o.pos[1], o.pos[2] + o.spec->height_m / 2 + kApproachClearance};
      goal.mat = top_down(grasp_yaw_);
      break;
    }
    case Move::kDescend: {
      const ObjectState o = object();
      const double z = std::max(kMinGraspZ, o.pos[2]);
      grasp_offset_ = z - (o.pos[2] - o.spec->height_m / 2);
      goal.pos = {o.pos[0], o.pos[1], z};
      break;
    }
    case Move::kLift:
      lift_start_z_ = object().pos[2];
      goal.pos[2] = options_.carry_height_m;
      break;
    case Move::kCarry: {
      plan_drop(phase.step, env);
      goal.pos = {drop_xy_[0], drop_xy_[1], options_.carry_height_m};
      goal.mat = top_down(drop_yaw_);
      break;
    }
    case Move::kLower: {
      const ObjectState t = env.object_state(step.target);
      const TabletopObject& held = *object().spec;
      const double top = t.pos[2] + t.spec->height_m / 2;
      const double floor = t.pos[2] - t.spec->height_m / 2;
      double bottom = top + 0.006;                       // stack
      if (t.spec->kind == kBin) bottom = top + 0.015;    // drop over the rim
      if (t.spec->kind == kBowl) bottom = floor + 0.02;  // set it down inside
      // Whatever already lies under the drop point (in the container or on the base) is stood
      // on, not pushed into.
      for (const TabletopObject& other : env.scene().objects) {
        if (!other.graspable() || other.name == step.object || other.name == step.target) continue;
        const ObjectState o = env.object_state(other.name);
        const double reach = t.spec->graspable() ? t.spec->size_m / 2
                                                 : footprint_radius(held) + footprint_radius(other);
        if (std::hypot(o.pos[0] - drop_xy_[0], o.pos[1] - drop_xy_[1]) < reach &&
            o.pos[2] > floor) {
          bottom = std::max(bottom, o.pos[2] + other.height_m / 2 + 0.01);
        }
      }
      goal.pos = {drop_xy_[0], drop_xy_[1], bottom + grasp_offset_};
      break;
    }
    case Move::kRetreat:
    case Move::kShoveUp:
      goal.pos[2] = options_.carry_height_m;
      break;
    case Move::kPreshove:
    case Move::kShoveDown:
    case Move::kShove: {
      const ObjectState o = object();
      const double n = std::hypot(step.push_dir[0], step.push_dir[1]);
      const double dx = step.push_dir[0] / n, dy = step.push_dir[1] / n;
      const double r = footprint_radius(*o.spec);
      if (phase.move == Move::kPreshove) {
        const double x = o.pos[0] - dx * (r + 0.025), y = o.pos[1] - dy * (r + 0.025);
        // Over the start point at carry height first, so the way down misses what was stacked.
        goal.pos = {x, y, options_.carry_height_m};
        goal.mat = top_down(std::atan2(y, x) + std::numbers::pi / 2);
      } else if (phase.move == Move::kShoveDown) {
        const double bottom = o.pos[2] - o.spec->height_m / 2;
        goal.pos[2] = std::max(kMinGraspZ, bottom + std::min(0.025, o.spec->height_m / 2));
      } else {
        const double travel = step.push_m + 0.035;
        goal.pos[0] += dx * travel;
        goal.pos[1] += dy * travel;
      }
      break;
    }
  }
  return goal;
}

void TabletopExpert::begin_phase(const TabletopEnv& env) {
  const Phase& phase = phases_[phase_];
  from_ = last_goal_;
  to_ = goal_for(phase, env);
  grip_from_ = grip_to_ = gripper_;
  double seconds = 0.0;
  const double dist =
      std::sqrt(std::pow(to_.pos[0] - from_.pos[0], 2) + std::pow(to_.pos[1] - from_.pos[1], 2) +
                std::pow(to_.pos[2] - from_.pos[2], 2));
  const auto rot = rotation_error(from_.mat, to_.mat);
  const double angle = std::sqrt(rot[0] * rot[0] + rot[1] * rot[1] + rot[2] * rot[2]);
  double speed = options_.speed_mps;
  switch (phase.move) {
    case Move::kDescend:
    case Move::kLift:
    case Move::kLower:
    case Move::kRetreat:
    case Move::kShoveDown:
    case Move::kShoveUp:
      speed = options_.slow_speed_mps;
      break;
    case Move::kShove:
      speed = options_.push_speed_mps;
      break;
    default:
      break;
  }
  seconds = std::max({0.4, dist / speed, angle / options_.turn_speed_rps});
  if (phase.move == Move::kClose) {
    grip_to_ = 0.0;
    seconds = options_.grip_s;
  }
  if (phase.move == Move::kOpen) {
    const TabletopObject& held = *env.object_state(steps_[phase.step].object).spec;
    grip_to_ = std::min(1.0, (grasp_width(held) + 0.03) / arm_spec().max_opening);
    seconds = options_.release_s;
  }
  if (phase.move == Move::kApproach) grip_to_ = 1.0;
  if (phase.move == Move::kPreshove) grip_to_ = 0.0;
  ticks_ = std::max(1, static_cast<int>(std::ceil(seconds / control_dt_ - 1e-9)));
  tick_ = 0;
  phase_started_ = true;
}

ExpertAction TabletopExpert::act(const TabletopEnv& env) {
  ExpertAction out;
  if (phase_ < phases_.size()) {
    if (!phase_started_) begin_phase(env);
    const Phase phase = phases_[phase_];
    if (phase.move == Move::kWait) {
      // Hold the pose; a bell wait ends once the bell has been heard, a stay never does.
      const bool bell_wait = wait_until_s_ >= 0 && phase_ == 0 && env.tabletop_task().requires_bell;
      if (bell_wait && env.time_s() + 1e-9 >= wait_until_s_) {
        ++phase_;
        phase_started_ = false;
      }
      out.target = seed_;
      out.gripper = gripper_;
      return out;
    }
    ++tick_;
    const double s = min_jerk(std::min(1.0, static_cast<double>(tick_) / ticks_));
    Pose pose;
    for (int k = 0; k < 3; ++k) pose.pos[k] = from_.pos[k] + s * (to_.pos[k] - from_.pos[k]);
    const auto rot = rotation_error(from_.mat, to_.mat);
    const double angle = std::sqrt(rot[0] * rot[0] + rot[1] * rot[1] + rot[2] * rot[2]);
    pose.mat = from_.mat;
    if (angle > 1e-9) {
      mjtNum axis[3] = {rot[0] / angle, rot[1] / angle, rot[2] / angle}, qd[4], q0[4], q1[4];
      mju_axisAngle2Quat(qd, axis, s * angle);
      mju_mat2Quat(q0, from_.mat.data());
      mju_mulQuat(q1, qd, q0);
      mju_quat2Mat(pose.mat.data(), q1);
    }
    gripper_ = grip_from_ + s * (grip_to_ - grip_from_);
    seed_ = env.ik().solve(pose, seed_).q;
    if (tick_ >= ticks_) {
      last_goal_ = to_;
      phase_started_ = false;
      ++phase_;
      if (phase.move == Move::kLift) {
        // Grasp check: the object rose with the gripper on it; else open, back off and retry.
        const ObjectState o = env.object_state(steps_[phase.step].object);
        const bool held = o.touched_by_gripper && o.pos[2] > lift_start_z_ + 0.05 &&
                          env.gripper_opening() > 0.004;
        if (!held) {
          ++grasp_failures_;
          if (++attempts_ < options_.max_grasp_attempts) {
            const std::vector<Phase> retry = {{Move::kOpen, phase.step},
                                              {Move::kApproach, phase.step},
                                              {Move::kDescend, phase.step},
                                              {Move::kClose, phase.step},
                                              {Move::kLift, phase.step}};
            phases_.insert(phases_.begin() + static_cast<std::ptrdiff_t>(phase_), retry.begin(),
                           retry.end());
          }
        } else {
          attempts_ = 0;
        }
      }
    }
  }
  out.target = seed_;
  out.gripper = gripper_;
  return out;
}

}  // namespace vla::sim::tabletop
