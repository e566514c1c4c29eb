#include "vla/sim/worlds/nav/nav_world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "vla/core/error.h"
#include "vla/core/json_command.h"
#include "vla/sim/drive_controller.h"
#include "vla/sim/worlds/nav/instructions.h"
#include "vla/sim/worlds/nav/nav_env.h"
#include "vla/sim/worlds/nav/nav_expert.h"
#include "vla/sim/worlds/nav/nav_layout.h"
#include "vla/sim/worlds/nav/nav_model.h"
#include "vla/sim/worlds/nav/nav_options.h"
#include "vla/sim/worlds/nav/nav_recording.h"
#include "vla/sim/worlds/nav/top_down_map.h"

namespace vla::sim::nav {
namespace {

constexpr double kAtRest = 1e-6;  // |v|, |omega| under this: the base stands still
constexpr std::size_t kMaxScenePath = 400;

nlohmann::json rect_json(const Rect& r) {
  return {{"x0", r.x0()}, {"y0", r.y0()}, {"x1", r.x1()}, {"y1", r.y1()}};
}

class TwistExpert : public Expert {
 public:
  Action next(const Env& env) override {
    const Twist t = twist_expert(as_nav(env));
    return Action::twist(t.v, t.omega);
  }
};

class JsonExpert : public Expert {
 public:
  Action next(const Env& env) override {
    return Action::command(json_expert(as_nav(env)).to_json_text());
  }
};

// A seed-001 command through the drive controller, one control period per next().
class DriveCommandRunner : public CommandRunner {
 public:
  std::string start(const std::string& text, const Env& env) override {
    const NavEnv& nav = as_nav(env);
    const JsonCommandParse parsed = parse_json_command(text, nav.config().command_limits);
    if (!parsed.command) return parsed.reason;
    command_ = *parsed.command;
    max_s_ = nav.config().max_command_s;
    period_s_ = 1.0 / nav.control_hz();
    controller_ = DriveController(nav.config().drive);
    if (!command_.is_stop()) controller_.start(command_, nav.robot_pose());
    return "";
  }
  bool is_stop() const override { return command_.is_stop(); }
  Action next(const Env& env) override {
    const Twist t = controller_.update_command(as_nav(env).robot_pose(), period_s_);
    return Action::twist(t.v, t.omega);
  }
  bool finished() const override { return controller_.finished(); }
  double max_duration_s() const override { return max_s_; }

 private:
  JsonCommand command_;
  DriveController controller_;
  double max_s_ = 30.0, period_s_ = 0.1;
};

class NavMirror : public LabelMirror {
 public:
  std::optional<std::string> mirror_command(const std::string& label) const override {
    // The env's default limits, as always: a label beyond them stays unmirrored.
    const JsonCommandParse parsed = parse_json_command(label, JsonCommandLimits{});
    if (!parsed.command) return std::nullopt;
    const JsonCommand mirrored = mirrored_label(*parsed.command);
    // An unchanged command keeps its text as written (canonical or not).
    return mirrored == *parsed.command ? label : mirrored.to_json_text();
  }
};

Features make_features() {
  const NavConfig c;
  const DriveLimits& d = c.drive;
  Features f;
  f.cameras = {{"front", c.image_width, c.image_height, 3, false},
               {"front_depth", c.image_width, c.image_height, 1, true}};
  f.state = {"x", "y", "yaw", "v", "omega"};
  ActionSpace twist;
  twist.interface = ActionInterface::kTwist;
  twist.names = {"v", "omega"};
  twist.min = {-d.max_speed_mps, -d.max_yaw_rate_rps};
  twist.max = {d.max_speed_mps, d.max_yaw_rate_rps};
  twist.max_rate = {d.max_accel_mps2, d.max_yaw_accel_rps2};
  twist.max_rate_change = {std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity()};
  ActionSpace json;
  json.interface = ActionInterface::kJsonCommand;
  json.names = {"distance_m", "angle_deg"};
  json.min = {0.0, 0.0};
  json.max = {c.command_limits.max_distance_m, c.command_limits.max_angle_deg};
  f.actions = {twist, json};
  return f;
}

class NavWorld : public World {
 public:
  std::string name() const override { return "nav"; }
  std::string description() const override {
    return "seed 001: a differential-drive robot finds a ball, a medical kit or a trash bin in "
           "a hospital ward from its front camera";
  }
  std::vector<std::string> targets() const override {
    std::vector<std::string> out;
    for (const auto& s : target_specs()) out.push_back(s.name);
    return out;
  }
  std::string default_target() const override { return "medkit"; }  // vla serve's, as before
  std::vector<std::string> instructions(const std::string& target,
                                        InstructionSplit split) const override {
    return nav::instructions(target, split);
  }
  const Features& features() const override { return features_; }

  std::unique_ptr<Env> make_env(const EnvOptions& o) const override {
    return std::make_unique<NavEnv>(nav_config(o));
  }
  std::unique_ptr<Expert> make_expert(ActionInterface interface) const override {
    if (interface == ActionInterface::kTwist) return std::make_unique<TwistExpert>();
    if (interface == ActionInterface::kJsonCommand) return std::make_unique<JsonExpert>();
    throw_invalid_argument("nav world: no expert for the " + to_string(interface) +
                           " interface (known: twist, json)");
  }
  std::unique_ptr<CommandRunner> make_command_runner() const override {
    return std::make_unique<DriveCommandRunner>();
  }

  // At a target: within radius_m of its surface and facing it. Visibility is not required: a
  // robot pressed against the target may not see its centre, but it has arrived.
  Judgement judge(const Env& env, const ArrivalTolerance& t) const override {
    const NavEnv& nav = as_nav(env);
    const double facing_rad = t.facing_deg * std::numbers::pi / 180.0;
    auto at = [&](const TargetView& v) {
      return v.present && v.distance_m <= t.radius_m && std::abs(v.bearing_rad) <= facing_rad;
    };
    Judgement out;
    const std::string& goal = nav.task().target;
    const TargetView gv = nav.view(goal);
    out.success = at(gv);
    out.goal_distance_m = gv.distance_m;
    out.goal_bearing_deg = gv.bearing_rad * 180.0 / std::numbers::pi;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& spec : target_specs()) {
      if (spec.name == goal) continue;
      const TargetView v = nav.view(spec.name);
      if (at(v) && v.distance_m < nearest) {
        nearest = v.distance_m;
        out.other_target = spec.name;
      }
    }
    return out;
  }
  // The base's positions under twist rows [v, omega] from its pose (unicycle, dt_s per row).
  std::vector<std::array<double, 3>> predicted_path(const Env& env,
                                                    const std::vector<std::vector<double>>& rows,
                                                    double dt_s) const override {
    Pose2 p = as_nav(env).robot_pose();
    std::vector<std::array<double, 3>> out;
    for (const std::vector<double>& row : rows) {
      if (row.size() < 2) return {};
      p.x += row[0] * std::cos(p.yaw) * dt_s;
      p.y += row[0] * std::sin(p.yaw) * dt_s;
      p.yaw += row[1] * dt_s;
      out.push_back({p.x, p.y, 0.0});
    }
    return out;
  }
  Motion motion(const Env& env) const override {
    const NavEnv& nav = as_nav(env);
    const Pose2 pose = nav.robot_pose();
    Motion m;
    m.position = {pose.x, pose.y};
    const Twist& t = nav.drive_setpoint();  // what the observation's state reports
    m.velocity = {t.v, t.omega};
    m.at_rest = std::abs(t.v) < kAtRest && std::abs(t.omega) < kAtRest;
    return m;
  }
  Workspace workspace(const Env& env) const override {
    const Rect& b = as_nav(env).room().bounds;
    return {{b.x0(), b.y0()}, {b.x1(), b.y1()}};
  }
  std::vector<double> hold_action(const Env&) const override { return {0.0, 0.0}; }

  nlohmann::json scene(const Env& env) const override {
    const NavEnv& nav = as_nav(env);
    const Layout& layout = ward_layout();
    nlohmann::json j;
    j["world"] = "nav";
    j["target"] = nav.task().target;
    j["instruction"] = nav.task().instruction;
    j["ward"] = rect_json(layout.outer);
    j["room"] = {{"name", nav.room().name}, {"bounds", rect_json(nav.room().bounds)}};
    j["walls"] = nlohmann::json::array();
    for (const auto& w : layout.walls) {
      j["walls"].push_back({{"cx", w.cx}, {"cy", w.cy}, {"hx", w.hx}, {"hy", w.hy}});
    }
    j["objects"] = nlohmann::json::array();
    for (const auto& o : nav.objects()) {
      if (!o.present) continue;
      j["objects"].push_back({{"name", o.name},
                              {"x", o.x},
                              {"y", o.y},
                              {"yaw", o.yaw},
                              {"half_x", o.half_x},
                              {"half_y", o.half_y},
                              {"circle", o.circle},
                              {"goal", o.name == nav.task().target}});
    }
    // The path, thinned evenly to a size a browser redraws cheaply; the last pose always kept.
    const auto& path = nav.path();
    j["path"] = nlohmann::json::array();
    const std::size_t stride = std::max<std::size_t>(1, path.size() / kMaxScenePath + 1);
    for (std::size_t i = 0; i < path.size(); i += stride) {
      j["path"].push_back({path[i].x, path[i].y});
    }
    if (!path.empty() && (path.size() - 1) % stride != 0) {
      j["path"].push_back({path.back().x, path.back().y});
    }
    const Pose2 pose = nav.robot_pose();
    j["pose"] = {{"x", pose.x}, {"y", pose.y}, {"yaw", pose.yaw}};
    j["steps"] = nav.steps();
    return j;
  }
  std::string scene_name(const Env& env) const override { return as_nav(env).room().name; }
  Image map_image(const Env& env, double pixels_per_metre) const override {
    return draw_top_down_map(as_nav(env), pixels_per_metre);
  }
  TracePoint trace_point(const Env& env) const override {
    const NavEnv& nav = as_nav(env);
    TracePoint p;
    if (!nav.path().empty()) {  // the pose after the last control step (none before the first)
      p.x = nav.path().back().x;
      p.y = nav.path().back().y;
      p.yaw = nav.path().back().yaw;
    }
    const TargetView g = nav.goal_view();
    p.goal_visible = g.visible;
    p.goal_distance_m = g.distance_m;
    p.goal_bearing_rad = g.bearing_rad;
    return p;
  }
  std::string success_rule(const ArrivalTolerance& t) const override {
    char rule[128];
    std::snprintf(rule, sizeof rule, "stopped within %g m of the named target facing it (+-%g deg)",
                  t.radius_m, t.facing_deg);
    return rule;
  }
  std::vector<CameraFeature> views() const override { return {{kChaseCamera, 320, 240}}; }
  bool place(Env& env, const std::vector<double>& state) const override {
    auto* nav = dynamic_cast<NavEnv*>(&env);
    if (!nav) throw Error(ErrorCategory::kInternal, "nav world: the env was not made by nav");
    return state.size() >= 3 && nav->place_robot({state[0], state[1], state[2]});
  }
  std::vector<std::string> describe_episode(const Env& env) const override {
    const NavEnv& nav = as_nav(env);
    return {"room " + nav.room().name + ", target " + nav.task().target};
  }
  std::string describe_step(const Env& env, const Action& action,
                            const StepResult& r) const override {
    const NavEnv& nav = as_nav(env);
    char line[96];
    std::snprintf(line, sizeof line, "distance %.3g m%s", nav.goal_view().distance_m,
                  r.collision ? "  COLLISION" : "");
    const bool text = nav.task().action_interface == ActionInterface::kJsonCommand;
    return (text ? action.text : std::string("twist")) + "  " + line;
  }
  const LabelMirror* mirror() const override { return &mirror_; }
  const Recording& recording() const override { return nav_recording(); }

 private:
  Features features_ = make_features();
  NavMirror mirror_;
};

}  // namespace

const World& nav_world() {
  static const NavWorld world;
  return world;
}

}  // namespace vla::sim::nav
