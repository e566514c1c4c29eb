#include "vla/sim/worlds/loco/loco_world.h"

#include <algorithm>
#include <cmath>

#include "vla/core/error.h"
#include "vla/sim/rl_task.h"
#include "vla/sim/worlds/loco/loco_env.h"
#include "vla/sim/worlds/loco/loco_gait_task.h"
#include "vla/sim/worlds/loco/loco_instructions.h"

namespace vla::sim::loco {
namespace {

const LocoEnv& as_loco(const Env& env) {
  const auto* e = dynamic_cast<const LocoEnv*>(&env);
  if (!e) throw Error(ErrorCategory::kInternal, "loco world: the env was not made by loco");
  return *e;
}

// Appends the 8 upper-body joints (their ranges) and the 2 grippers (0 closed … 1 open): the
// tail both interfaces share.
void append_upper_body(ActionSpace& s) {
  for (int i = 0; i < kUpperJoints; ++i) {
    s.names.push_back(upper_joint_names()[i]);
    s.min.push_back(upper_joint_ranges()[i][0]);
    s.max.push_back(upper_joint_ranges()[i][1]);
  }
  for (const char* g : {"l_gripper", "r_gripper"}) {
    s.names.push_back(g);
    s.min.push_back(0.0);
    s.max.push_back(1.0);
  }
}

ActionSpace command_space() {
  ActionSpace s;
  s.interface = ActionInterface::kLocoCommand;
  s.names = {"forward", "lateral", "yaw", "stance_m"};
  s.min = {-1, -1, -1, kMinStanceM};
  s.max = {1, 1, 1, kMaxStanceM};
  append_upper_body(s);
  // Flags switch at once; joints follow at the servos' pace.
  s.max_rate.assign(s.names.size(), 3.0);
  s.max_rate_change.assign(s.names.size(), 100.0);
  for (int k = 0; k < 3; ++k) s.max_rate[k] = s.max_rate_change[k] = 1e6;
  return s;
}

ActionSpace joint_space() {
  ActionSpace s;
  s.interface = ActionInterface::kJointPosition;
  for (int i = 0; i < kLegJoints; ++i) {
    s.names.push_back(leg_joint_names()[i]);
    s.min.push_back(leg_joint_ranges()[i][0]);
    s.max.push_back(leg_joint_ranges()[i][1]);
  }
  append_upper_body(s);
  s.max_rate.assign(s.names.size(), 8.0);
  s.max_rate_change.assign(s.names.size(), 400.0);
  return s;
}

Features make_features() {
  Features f;
  f.cameras = {{"head", kDefaultImage, kDefaultImage, 3, false}};
  f.state = state_names();
  f.actions = {command_space(), joint_space()};
  return f;
}

class LocoWorld : public World {
 public:
  std::string name() const override { return "loco"; }
  std::string description() const override {
    return "a four-legged robot with a humanoid upper body packs a bag, loads a box onto a "
           "cart or pushes a cart to a mark (seed 004)";
  }
  std::vector<std::string> targets() const override { return task_names(); }
  std::vector<std::string> instructions(const std::string& target,
                                        InstructionSplit split) const override {
    check_target(target);
    std::vector<std::string> out;
    for (const char* side : {"left", "right"}) {
      const auto all = task_phrasings(parse_task(target), side);
      for (std::size_t i = 0; i < all.size(); ++i) {
        const bool keep = split == InstructionSplit::kAll ||
                          is_held_out_index(i) == (split == InstructionSplit::kHeldOut);
        if (keep && std::find(out.begin(), out.end(), all[i]) == out.end()) {
          out.push_back(all[i]);
        }
      }
    }
    return out;
  }
  const Features& features() const override { return features_; }
  std::unique_ptr<Env> make_env(const EnvOptions& options) const override {
    return std::make_unique<LocoEnv>(options);
  }
  std::unique_ptr<Expert> make_expert(ActionInterface) const override {
    throw_invalid_argument(
        "the loco world has no scripted expert yet: its experts walk through the trained "
        "low-level controller (`vla train --task loco --recipe lmo`), which comes first");
  }
  std::string success_rule(const ArrivalTolerance&) const override {
    return "every subgoal of the task reached (bag packing: grasp, sidestep, squat, place; box "
           "loading: squat, grasp, rise, turn, place; cart pushing: grab, push, heading, stop)";
  }
  Judgement judge(const Env& env, const ArrivalTolerance&) const override {
    const LocoEnv& e = as_loco(env);
    Judgement j;
    j.success = e.progress().success();
    j.subgoals = e.progress().subgoals();
    return j;
  }
  Motion motion(const Env& env) const override {
    const LocoEnv& e = as_loco(env);
    const BaseState b = e.body().base(e.data());
    const bool rest = std::abs(b.heading_vel[0]) < 0.03 && std::abs(b.heading_vel[1]) < 0.03 &&
                      std::abs(b.angular_vel[2]) < 0.05;
    return Motion{{b.x, b.y}, {b.heading_vel[0], b.heading_vel[1], b.angular_vel[2]}, rest};
  }
  Workspace workspace(const Env& env) const override {
    const LocoScene& s = as_loco(env).scene();
    return {{-s.room_half_x, -s.room_half_y}, {s.room_half_x, s.room_half_y}};
  }
  std::vector<double> hold_action(const Env& env) const override {
    return as_loco(env).hold_action();
  }
  nlohmann::json scene(const Env& env) const override;
  std::string scene_name(const Env& env) const override {
    return to_string(as_loco(env).scene().task);
  }
  TracePoint trace_point(const Env& env) const override {
    const LocoEnv& e = as_loco(env);
    const BaseState b = e.body().base(e.data());
    return TracePoint{b.x, b.y, b.yaw, false, 0.0, 0.0};
  }
  std::vector<CameraFeature> views() const override { return {{"overview", 320, 240, 3, false}}; }
  std::vector<std::string> describe_episode(const Env& env) const override {
    const LocoEnv& e = as_loco(env);
    std::string goals;
    for (const auto& g : e.progress().subgoals()) goals += (goals.empty() ? "" : ", ") + g.name;
    return {"task " + to_string(e.scene().task) + ": " + goals};
  }
  std::string describe_step(const Env& env, const Action&, const StepResult&) const override {
    const LocoEnv& e = as_loco(env);
    std::string line;
    for (const auto& g : e.progress().subgoals()) {
      line += (line.empty() ? "" : " ") + g.name + (g.done ? "+" : "-");
    }
    return line + (e.fallen() ? " (fallen)" : "");
  }
  std::vector<std::string> rl_tasks() const override { return {"lmo", "velocity"}; }
  std::unique_ptr<RlTask> make_rl_task(const std::string& name,
                                       const RlOptions& options) const override {
    if (name == "lmo") return make_gait_task(GaitKind::kLmo, options);
    if (name == "velocity") return make_gait_task(GaitKind::kVelocity, options);
    return World::make_rl_task(name, options);
  }

 private:
  Features features_ = make_features();
};

nlohmann::json LocoWorld::scene(const Env& env) const {
  const LocoEnv& e = as_loco(env);
  const LocoScene& s = e.scene();
  nlohmann::json j;
  j["world"] = "loco";
  j["target"] = to_string(s.task);
  j["instruction"] = e.task().instruction;
  j["room"] = {{"name", to_string(s.task)},
               {"bounds",
                {{"x0", -s.room_half_x},
                 {"y0", -s.room_half_y},
                 {"x1", s.room_half_x},
                 {"y1", s.room_half_y}}}};
  j["objects"] = nlohmann::json::array();
  for (const Prop& p : s.props) {
    const auto at = e.prop_position(p);  // movable props: where they are now
    const double x = at[0], y = at[1];
    j["objects"].push_back({{"name", p.name},
                            {"x", x},
                            {"y", y},
                            {"half_x", p.half[0]},
                            {"half_y", p.half[1]},
                            {"circle", p.kind == PropKind::kMark},
                            {"goal", p.kind == PropKind::kContainer || p.kind == PropKind::kMark}});
  }
  const BaseState b = e.body().base(e.data());
  j["pose"] = {{"x", b.x}, {"y", b.y}, {"yaw", b.yaw}};
  j["steps"] = e.steps();
  j["subgoals"] = nlohmann::json::array();
  for (const auto& g : e.progress().subgoals()) {
    j["subgoals"].push_back({{"name", g.name}, {"done", g.done}, {"value", g.value}});
  }
  return j;
}

}  // namespace

const World& loco_world() {
  static const LocoWorld world;
  return world;
}

}  // namespace vla::sim::loco
