#include "vla/sim/worlds/tabletop/tabletop_world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "vla/core/error.h"
#include "vla/sim/worlds/tabletop/tabletop_bell_suite.h"
#include "vla/sim/worlds/tabletop/tabletop_ee_converter.h"
#include "vla/sim/worlds/tabletop/tabletop_env.h"
#include "vla/sim/worlds/tabletop/tabletop_expert.h"
#include "vla/sim/worlds/tabletop/tabletop_instruct_suite.h"
#include "vla/sim/worlds/tabletop/tabletop_instructions.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"
#include "vla/sim/worlds/tabletop/tabletop_model.h"
#include "vla/sim/worlds/tabletop/tabletop_options.h"
#include "vla/sim/worlds/tabletop/tabletop_recording.h"

namespace vla::sim::tabletop {
namespace {

constexpr double kAtRestRadPerS = 1e-3;
// Subgoal thresholds: the grasp point within this of the object's centre (a top-down grasp
// closes with it a few mm from the centre), and the object this far above its start while held.
constexpr double kReachedM = 0.03;
constexpr double kLiftedM = 0.03;

// The first active step's stages (TabletopEnv::progress): reached, grasped (pick and stack),
// then placed / pushed (the step's own detector has held). Stay steps have none.
std::vector<Subgoal> first_step_subgoals(const TabletopEnv& t) {
  if (t.active_steps().empty() || t.progress().closest_m < 0) return {};
  const TaskStep& step = t.active_steps().front();
  const TabletopEnv::Progress& p = t.progress();
  const bool done = !t.steps_done().empty() && t.steps_done().front();
  const bool push = step.verb == "push";
  const bool grasped = !push && p.lift_m >= kLiftedM;
  // The stages are cumulative: an off-centre grasp that lifted the object has reached it.
  std::vector<Subgoal> out{{"reached", p.closest_m <= kReachedM || grasped || done, p.closest_m}};
  if (push) {
    out.push_back({"pushed", done, done ? 1.0 : 0.0});
    return out;
  }
  out.push_back({"grasped", grasped || done, p.lift_m});
  out.push_back({step.verb == "stack" ? "stacked" : "placed", done, done ? 1.0 : 0.0});
  return out;
}

// TabletopExpert in one of the arm interfaces; it plans at its first call (one per episode).
class ArmExpert : public Expert {
 public:
  explicit ArmExpert(ActionInterface interface, const ExpertOptions& options = {})
      : interface_(interface), expert_(options) {}
  Action next(const Env& env) override {
    const TabletopEnv& t = as_tabletop(env);
    if (!planned_) {
      expert_.reset(t);
      planned_ = true;
    }
    const ExpertAction a = expert_.act(t);
    switch (interface_) {
      case ActionInterface::kJointDelta:
        return Action::vector(t.joint_delta_action(a.target, a.gripper));
      case ActionInterface::kEndEffectorDelta:
        return Action::vector(t.ee_delta_action(a.target, a.gripper));
      default:
        return Action::vector(a.joint_position());
    }
  }

 private:
  ActionInterface interface_;
  TabletopExpert expert_;
  bool planned_ = false;
};

Features make_features() {
  const TabletopConfig c;
  const ArmSpec& arm = arm_spec();
  const double inf = std::numeric_limits<double>::infinity();
  Features f;
  f.cameras = {{kOverheadCamera, c.image_width, c.image_height, 3, false},
               {kFrontCamera, c.image_width, c.image_height, 3, false},
               {kWristCamera, c.image_width, c.image_height, 3, true}};
  for (const char* n : arm.names) f.state.push_back(n);
  f.state.push_back("gripper_opening_m");
  f.audio = true;
  ActionSpace joints;
  joints.interface = ActionInterface::kJointPosition;
  for (int i = 0; i < kArmJoints; ++i) {
    joints.names.push_back(arm.names[i]);
    joints.min.push_back(arm.lower[i]);
    joints.max.push_back(arm.upper[i]);
    // A target further than max_target_step_rad per control period is clamped by the world.
    joints.max_rate.push_back(c.max_target_step_rad * c.control_hz);
    joints.max_rate_change.push_back(inf);
  }
  joints.names.push_back("gripper");
  joints.min.push_back(0.0);
  joints.max.push_back(1.0);
  joints.max_rate.push_back(inf);
  joints.max_rate_change.push_back(inf);
  ActionSpace delta = joints;
  delta.interface = ActionInterface::kJointDelta;
  for (int i = 0; i < kArmJoints; ++i) {
    delta.min[i] = -c.max_target_step_rad;
    delta.max[i] = c.max_target_step_rad;
  }
  ActionSpace ee;
  ee.interface = ActionInterface::kEndEffectorDelta;
  ee.names = {"dx", "dy", "dz", "drx", "dry", "drz", "gripper"};
  ee.min = {-c.max_ee_step_m,
            -c.max_ee_step_m,
            -c.max_ee_step_m,
            -c.max_ee_step_rad,
            -c.max_ee_step_rad,
            -c.max_ee_step_rad,
            0.0};
  ee.max = {c.max_ee_step_m,
            c.max_ee_step_m,
            c.max_ee_step_m,
            c.max_ee_step_rad,
            c.max_ee_step_rad,
            c.max_ee_step_rad,
            1.0};
  ee.max_rate.assign(7, inf);
  ee.max_rate_change.assign(7, inf);
  f.actions = {joints, delta, ee};
  return f;
}

class TabletopWorld : public World {
 public:
  std::string name() const override { return "tabletop"; }
  std::string description() const override {
    return "seeds 000/002/003: a 6-DoF arm with a parallel gripper picks, places, stacks and "
           "pushes objects on a table from an instruction (and, for the bell, a sound)";
  }
  std::vector<std::string> targets() const override { return task_families(); }
  std::vector<std::string> instructions(const std::string& target,
                                        InstructionSplit split) const override {
    return paraphrase_templates(target, split);
  }
  const Features& features() const override { return features_; }

  std::unique_ptr<Env> make_env(const EnvOptions& o) const override {
    return std::make_unique<TabletopEnv>(tabletop_config(o));
  }
  std::unique_ptr<Expert> make_expert(ActionInterface interface) const override {
    if (!features_.takes(interface)) {
      throw_invalid_argument("tabletop world: no expert for the " + to_string(interface) +
                             " interface (known: joint_position, joint_delta, ee_delta)");
    }
    return std::make_unique<ArmExpert>(interface);
  }
  // Bell episodes: the task at once, without waiting for the bell (negatives too).
  std::unique_ptr<Expert> make_uncued_expert(ActionInterface interface) const override {
    make_expert(interface);  // the same refusal
    ExpertOptions options;
    options.wait_for_bell = false;
    return std::make_unique<ArmExpert>(interface, options);
  }
  std::unique_ptr<ActionConverter> make_action_converter(ActionInterface from) const override {
    if (from != ActionInterface::kEndEffectorDelta) return nullptr;
    return std::make_unique<EeDeltaToJoints>();
  }

  Judgement judge(const Env& env, const ArrivalTolerance&) const override {
    Judgement j;
    j.success = as_tabletop(env).success();
    j.subgoals = first_step_subgoals(as_tabletop(env));
    return j;
  }
  Motion motion(const Env& env) const override {
    const TabletopEnv& t = as_tabletop(env);
    Motion m;
    const Pose tcp = t.tcp_pose();
    m.position.assign(tcp.pos.begin(), tcp.pos.end());
    const JointVector v = t.joint_velocities();
    m.velocity.assign(v.begin(), v.end());
    m.at_rest =
        std::all_of(v.begin(), v.end(), [](double x) { return std::abs(x) < kAtRestRadPerS; });
    return m;
  }
  // The tool's position at each row's joint targets (forward kinematics; the gripper value is
  // not a position). Rows the arm would not reach in a period still show where they aim.
  std::vector<std::array<double, 3>> predicted_path(const Env& env,
                                                    const std::vector<std::vector<double>>& rows,
                                                    double) const override {
    const TabletopEnv& t = as_tabletop(env);
    std::vector<std::array<double, 3>> out;
    for (const std::vector<double>& row : rows) {
      if (row.size() < static_cast<std::size_t>(kArmJoints)) return {};
      JointVector q{};
      std::copy_n(row.begin(), kArmJoints, q.begin());
      out.push_back(t.ik().forward(q).pos);
    }
    return out;
  }
  std::vector<double> hold_action(const Env& env) const override {
    const TabletopEnv& t = as_tabletop(env);
    const JointVector q = t.joint_positions();
    std::vector<double> a(q.begin(), q.end());
    a.push_back(t.gripper_command());
    return a;
  }

  // Top down: the table, the objects (x, y footprints), the arm's joint chain as "links" and
  // the grasp point as the pose.
  nlohmann::json scene(const Env& env) const override {
    const TabletopEnv& t = as_tabletop(env);
    nlohmann::json j;
    j["world"] = "tabletop";
    j["target"] = t.task().target;
    j["instruction"] = t.task().instruction;
    j["room"] = {
        {"name", "table"},
        {"bounds", {{"x0", kTableX0}, {"y0", kTableY0}, {"x1", kTableX1}, {"y1", kTableY1}}}};
    std::vector<std::string> goals;
    for (const auto& s : t.active_steps()) {
      if (!s.object.empty()) goals.push_back(s.object);
    }
    j["objects"] = nlohmann::json::array();
    for (const auto& o : t.scene().objects) {
      const ObjectState s = t.object_state(o.name);
      const bool round = o.kind != kCube && o.kind != kSponge && o.kind != kBin;
      const double half = o.kind == kBin ? kBinOuter / 2 : o.size_m / 2;
      const double half_y = o.kind == kSponge ? sponge_width(o) / 2 : half;
      const double yaw = std::atan2(s.mat[3], s.mat[0]);
      char colour[8];
      std::snprintf(colour, sizeof colour, "#%02x%02x%02x",
                    static_cast<int>(std::lround(o.rgb[0] * 255)),
                    static_cast<int>(std::lround(o.rgb[1] * 255)),
                    static_cast<int>(std::lround(o.rgb[2] * 255)));
      j["objects"].push_back(
          {{"name", o.name},
           {"x", s.pos[0]},
           {"y", s.pos[1]},
           {"yaw", yaw},
           {"half_x", half},
           {"half_y", half_y},
           {"circle", round},
           {"colour", colour},
           {"goal", std::find(goals.begin(), goals.end(), o.name) != goals.end()}});
    }
    j["links"] = nlohmann::json::array();
    for (const auto& p : t.arm_points()) j["links"].push_back({p[0], p[1], p[2]});
    const Pose tcp = t.tcp_pose();
    j["pose"] = {{"x", tcp.pos[0]}, {"y", tcp.pos[1]}, {"yaw", std::atan2(tcp.mat[3], tcp.mat[0])}};
    j["gripper_opening_m"] = t.gripper_opening();
    j["steps"] = t.steps();
    return j;
  }
  std::string scene_name(const Env& env) const override {
    return as_tabletop(env).tabletop_task().family;
  }
  std::string success_rule(const ArrivalTolerance&) const override {
    return "every step of the task done in order and all holding at once (objects in or on "
           "their places); bell tasks: no arm motion before the bell, none at all without one";
  }
  std::vector<std::string> describe_episode(const Env& env) const override {
    const TabletopEnv& t = as_tabletop(env);
    std::vector<std::string> lines{"family " + t.tabletop_task().family};
    for (const auto& s : t.active_steps()) {
      lines.push_back("step " + s.verb + (s.object.empty() ? "" : " " + s.object) +
                      (s.target.empty() ? "" : " -> " + s.target));
    }
    if (t.tabletop_task().requires_bell) {
      char line[64];
      std::snprintf(line, sizeof line, "bell at %.2f s", t.bell_time_s());
      lines.emplace_back(t.bell_episode() ? line : "no bell: the arm must stay still");
    }
    return lines;
  }
  std::string describe_step(const Env& env, const Action&, const StepResult&) const override {
    std::string done;
    for (bool d : as_tabletop(env).steps_done()) done += d ? '1' : '0';
    return "steps done " + (done.empty() ? std::string("-") : done);
  }
  AudioClip episode_audio(const Env& env) const override {
    return as_tabletop(env).episode_audio();
  }
  const Recording& recording() const override { return tabletop_recording(); }
  std::vector<std::string> suites() const override {
    if (!bell_suite_available()) return {kInstructSuite};
    return {kInstructSuite, kBellSuite};
  }
  BenchmarkSuite suite(const std::string& name, const SuiteRequest& request) const override {
    if (name == kInstructSuite) return instruct_suite(request);
    if (name == kBellSuite) return bell_suite(request);
    return World::suite(name, request);
  }
  // On the wire the gripper is a joint whose position is the finger gap in metres, as the
  // state reports it; the action's gripper is the command s = gap / max_opening.
  std::vector<std::string> joint_names() const override {
    const ArmSpec& arm = arm_spec();
    std::vector<std::string> names(arm.names.begin(), arm.names.end());
    names.emplace_back("gripper");
    return names;
  }
  std::vector<double> joint_action(const std::vector<double>& positions,
                                   const std::vector<double>& state) const override {
    std::vector<double> action = World::joint_action(positions, state);
    action.back() /= arm_spec().max_opening;
    return action;
  }

 private:
  Features features_ = make_features();
};

}  // namespace

const World& tabletop_world() {
  static const TabletopWorld world;
  return world;
}

}  // namespace vla::sim::tabletop
