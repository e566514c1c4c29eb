#include "vla/sim/worlds/probe/probe_world.h"

#include <algorithm>
#include <cmath>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/env_settings.h"

namespace vla::sim::probe {
namespace {

constexpr double kMaxStepM = 0.1;  // per control step and axis
constexpr double kReachM = 0.05;   // success: the pointer within this of the mark
constexpr int kDefaultSize = 32;
constexpr int kDefaultSteps = 60;

struct Mark {
  const char* name;
  double x, y;
};
constexpr Mark kMarks[] = {{"left", -0.6, 0.0}, {"right", 0.6, 0.0}};

const Mark& mark(const std::string& target) {
  for (const Mark& m : kMarks) {
    if (target == m.name) return m;
  }
  throw_invalid_argument("unknown probe target '" + target + "'; known: left, right");
}

std::vector<std::string> phrasings(const std::string& target) {
  mark(target);
  return {"go " + target, "move to the " + target + " mark", "head " + target,
          "reach the " + target + " target"};  // index 3: held out
}

class ProbeEnv : public Env {
 public:
  explicit ProbeEnv(const EnvOptions& o)
      : width_(o.image_width > 0 ? o.image_width : kDefaultSize),
        height_(o.image_height > 0 ? o.image_height : kDefaultSize),
        render_(o.render),
        control_hz_(o.control_hz > 0 ? o.control_hz : 10.0),
        max_steps_(o.max_steps > 0 ? o.max_steps : kDefaultSteps) {
    apply_env_settings("probe", o.settings, {{"reach_m", &reach_m_}});
    if (!(reach_m_ > 0.0)) throw_invalid_argument("probe world: reach_m must be positive");
  }

  Observation reset(std::uint64_t seed, const TaskSpec& task) override {
    if (task.action_interface != ActionInterface::kJointDelta) {
      throw_invalid_argument("probe world takes joint_delta actions [dx, dy], not " +
                             to_string(task.action_interface));
    }
    task_ = task;
    if (task_.target.empty()) task_.target = kMarks[0].name;
    goal_ = &mark(task_.target);
    Rng rng(mix_seed(seed, 1));
    x_ = rng.uniform(-0.9, 0.9);
    y_ = rng.uniform(-0.9, 0.9);
    if (task_.instruction.empty()) {
      const auto all = phrasings(task_.target);
      task_.instruction = task.held_out_instructions ? all[3] : all[rng.uniform_int(0, 2)];
    }
    budget_ = task.max_steps > 0 ? task.max_steps : max_steps_;
    steps_ = 0;
    done_ = false;
    return observe();
  }

  StepResult step(const Action& action) override {
    StepResult r;
    if (done_ || action.values.size() != 2 || !std::isfinite(action.values[0]) ||
        !std::isfinite(action.values[1])) {
      r.rejected = true;
      r.reason = done_ ? "the episode is over; call reset()"
                       : "probe action needs 2 finite values [dx, dy]";
    } else {
      const double dx = std::clamp(action.values[0], -kMaxStepM, kMaxStepM);
      const double dy = std::clamp(action.values[1], -kMaxStepM, kMaxStepM);
      r.clamped = dx != action.values[0] || dy != action.values[1];
      x_ = std::clamp(x_ + dx, -1.0, 1.0);
      y_ = std::clamp(y_ + dy, -1.0, 1.0);
      r.control_steps = 1;
    }
    if (!done_) ++steps_;
    r.success = success();
    r.truncated = !r.success && steps_ >= budget_;
    done_ = done_ || r.success || r.truncated;
    r.done = done_;
    r.reward = r.success ? 1.0 : 0.0;
    r.observation = observe();
    return r;
  }

  Observation observe() override {
    Observation obs;
    obs.state = {x_, y_};
    obs.instruction = task_.instruction;
    obs.time_s = steps_ / control_hz_;
    if (render_) obs.images["front"] = render_camera("front", width_, height_);
    return obs;
  }

  // White plane, the goal mark red, the other grey, the pointer blue (x right, y up).
  Image render_camera(const std::string& camera, int width, int height) override {
    if (camera != "front") throw_invalid_argument("probe world has one camera, \"front\"");
    Image img(width, height, 3);
    std::fill(img.pixels.begin(), img.pixels.end(), std::uint8_t{255});
    auto dot = [&](double x, double y, std::array<std::uint8_t, 3> rgb) {
      const int cx = static_cast<int>(std::lround((x + 1.0) / 2.0 * (width - 1)));
      const int cy = static_cast<int>(std::lround((1.0 - y) / 2.0 * (height - 1)));
      for (int py = std::max(0, cy - 1); py <= std::min(height - 1, cy + 1); ++py) {
        for (int px = std::max(0, cx - 1); px <= std::min(width - 1, cx + 1); ++px) {
          for (int k = 0; k < 3; ++k) img.at(px, py, k) = rgb[k];
        }
      }
    };
    for (const Mark& m : kMarks) {
      dot(m.x, m.y,
          &m == goal_ ? std::array<std::uint8_t, 3>{220, 30, 30}
                      : std::array<std::uint8_t, 3>{150, 150, 150});
    }
    dot(x_, y_, {30, 60, 220});
    return img;
  }

  const TaskSpec& task() const override { return task_; }
  int steps() const override { return steps_; }
  bool success() const override { return distance() <= reach_m_; }
  double physics_hz() const override { return control_hz_; }
  double control_hz() const override { return control_hz_; }

  double distance() const { return std::hypot(goal_->x - x_, goal_->y - y_); }
  double reach_m() const { return reach_m_; }
  // Inside the plane only (the pointer's own clamp).
  bool place(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > 1.0 || std::abs(y) > 1.0) {
      return false;
    }
    x_ = x;
    y_ = y;
    return true;
  }
  double x() const { return x_; }
  double y() const { return y_; }
  const Mark& goal() const { return *goal_; }

 private:
  int width_, height_;
  bool render_;
  double control_hz_;
  int max_steps_, budget_ = kDefaultSteps;
  double reach_m_ = kReachM;  // setting "reach_m"
  TaskSpec task_;
  const Mark* goal_ = &kMarks[0];
  double x_ = 0.0, y_ = 0.0;
  int steps_ = 0;
  bool done_ = false;
};

const ProbeEnv& as_probe(const Env& env) {
  const auto* p = dynamic_cast<const ProbeEnv*>(&env);
  if (!p) throw Error(ErrorCategory::kInternal, "probe world: the env was not made by probe");
  return *p;
}

// Straight at the mark, at most one step's length per axis.
class ProbeExpert : public Expert {
 public:
  Action next(const Env& env) override {
    const ProbeEnv& p = as_probe(env);
    return Action::vector({std::clamp(p.goal().x - p.x(), -kMaxStepM, kMaxStepM),
                           std::clamp(p.goal().y - p.y(), -kMaxStepM, kMaxStepM)});
  }
};

Features make_features() {
  Features f;
  f.cameras = {{"front", kDefaultSize, kDefaultSize, 3, false}};
  f.state = {"x", "y"};
  ActionSpace delta;
  delta.interface = ActionInterface::kJointDelta;
  delta.names = {"dx", "dy"};
  delta.min = {-kMaxStepM, -kMaxStepM};
  delta.max = {kMaxStepM, kMaxStepM};
  delta.max_rate = {10.0, 10.0};
  delta.max_rate_change = {1000.0, 1000.0};
  f.actions = {delta};
  return f;
}

class ProbeWorld : public World {
 public:
  std::string name() const override { return "probe"; }
  std::string description() const override {
    return "test-only: a pointer on a plane moves to the left or right mark";
  }
  std::vector<std::string> targets() const override { return {"left", "right"}; }
  std::vector<std::string> instructions(const std::string& target,
                                        InstructionSplit split) const override {
    const auto all = phrasings(target);
    if (split == InstructionSplit::kAll) return all;
    std::vector<std::string> out;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (is_held_out_index(i) == (split == InstructionSplit::kHeldOut)) out.push_back(all[i]);
    }
    return out;
  }
  const Features& features() const override { return features_; }
  std::unique_ptr<Env> make_env(const EnvOptions& options) const override {
    return std::make_unique<ProbeEnv>(options);
  }
  std::unique_ptr<Expert> make_expert(ActionInterface interface) const override {
    if (interface != ActionInterface::kJointDelta) {
      throw_invalid_argument("probe world: no expert for " + to_string(interface));
    }
    return std::make_unique<ProbeExpert>();
  }
  std::string success_rule(const ArrivalTolerance&) const override {
    return "the pointer within reach_m (default 0.05) of the named mark";
  }
  bool place(Env& env, const std::vector<double>& state) const override {
    auto* p = dynamic_cast<ProbeEnv*>(&env);
    if (!p) throw Error(ErrorCategory::kInternal, "probe world: the env was not made by probe");
    return state.size() >= 2 && p->place(state[0], state[1]);
  }
  Judgement judge(const Env& env, const ArrivalTolerance&) const override {
    const ProbeEnv& p = as_probe(env);
    Judgement j;
    j.success = p.success();
    j.goal_distance_m = p.distance();
    return j;
  }
  Motion motion(const Env& env) const override {
    const ProbeEnv& p = as_probe(env);
    return Motion{{p.x(), p.y()}, {0.0, 0.0}, true};
  }
  Workspace workspace(const Env&) const override { return {{-1.0, -1.0}, {1.0, 1.0}}; }
  std::vector<double> hold_action(const Env&) const override { return {0.0, 0.0}; }
  nlohmann::json scene(const Env& env) const override {
    const ProbeEnv& p = as_probe(env);
    nlohmann::json j;
    j["world"] = "probe";
    j["target"] = p.task().target;
    j["instruction"] = p.task().instruction;
    j["room"] = {{"name", "plane"},
                 {"bounds", {{"x0", -1.0}, {"y0", -1.0}, {"x1", 1.0}, {"y1", 1.0}}}};
    j["objects"] = nlohmann::json::array();
    for (const Mark& m : kMarks) {
      j["objects"].push_back({{"name", m.name},
                              {"x", m.x},
                              {"y", m.y},
                              {"circle", true},
                              {"half_x", p.reach_m()},
                              {"goal", &m == &p.goal()}});
    }
    j["pose"] = {{"x", p.x()}, {"y", p.y()}, {"yaw", 0.0}};
    j["steps"] = p.steps();
    return j;
  }

 private:
  Features features_ = make_features();
};

}  // namespace

const World& probe_world() {
  static const ProbeWorld world;
  return world;
}

}  // namespace vla::sim::probe
