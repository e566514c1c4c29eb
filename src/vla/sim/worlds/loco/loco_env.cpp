#include "vla/sim/worlds/loco/loco_env.h"

#include <algorithm>
#include <cmath>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/loco/loco_instructions.h"
#include "vla/sim/worlds/loco/loco_model.h"

namespace vla::sim::loco {
namespace {

constexpr double kPhysicsHz = 250.0;
constexpr int kOffscreen = 480;  // the largest camera a caller may ask render_camera for

bool near_flag(double v) {
  return std::abs(v - std::round(v)) < 1e-6 && std::abs(v) <= 1.0;
}

}  // namespace

const std::vector<std::string>& state_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = upper_joint_names();
    for (const char* s :
         {"l_gripper", "r_gripper", "base_height", "forward_vel", "lateral_vel", "yaw_rate"}) {
      n.push_back(s);
    }
    return n;
  }();
  return names;
}

LocoEnv::LocoEnv(const EnvOptions& o)
    : options_(o),
      width_(o.image_width > 0 ? o.image_width : kDefaultImage),
      height_(o.image_height > 0 ? o.image_height : kDefaultImage) {
  if (!o.settings.empty()) {
    throw_invalid_argument("the loco world takes no settings (got '" + o.settings.begin()->first +
                           "')");
  }
  if (width_ > kOffscreen || height_ > kOffscreen) {
    throw_invalid_argument("loco cameras are at most " + std::to_string(kOffscreen) + " pixels");
  }
  if (!o.controller.empty()) controller_ = GaitController::load(o.controller);
}

LocoEnv::~LocoEnv() = default;

Observation LocoEnv::reset(std::uint64_t seed, const TaskSpec& task) {
  const ActionInterface ai = task.action_interface;
  if (ai != ActionInterface::kLocoCommand && ai != ActionInterface::kJointPosition) {
    throw_invalid_argument("the loco world takes loco_command or joint_position actions, not " +
                           to_string(ai));
  }
  if (ai == ActionInterface::kLocoCommand && !controller_) {
    throw Error(ErrorCategory::kUnsupported,
                "loco_command actions need a trained low-level controller: train one with "
                "`vla train --task loco --recipe lmo` and pass its actor.safetensors as the "
                "controller (EnvOptions::controller, --controller)");
  }
  const double base_hz = ai == ActionInterface::kLocoCommand ? kControllerHz : kPhysicsHz;
  control_hz_ = options_.control_hz > 0 ? options_.control_hz
                                        : (ai == ActionInterface::kLocoCommand ? 10.0 : 50.0);
  const double ratio = base_hz / control_hz_;
  if (!(control_hz_ > 0) || std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1) {
    throw_invalid_argument("loco control rate " + std::to_string(control_hz_) + " Hz must divide " +
                           std::to_string(base_hz) + " Hz");
  }
  task_ = task;
  if (task_.target.empty()) task_.target = task_names().front();
  scene_ = make_scene(parse_task(task_.target), seed);
  if (task_.instruction.empty()) {
    const auto& p = scene_.props;
    const bool left = std::any_of(p.begin(), p.end(), [](const Prop& q) {
      return (q.kind == PropKind::kContainer || q.kind == PropKind::kCart) && q.y > 0.2;
    });
    const auto all = task_phrasings(scene_.task, left ? "left" : "right");
    std::vector<std::string> pool;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (is_held_out_index(i) == task.held_out_instructions) pool.push_back(all[i]);
    }
    task_.instruction = pool[mix_seed(seed, 3) % pool.size()];
  }
  LocoModelOptions mo;
  mo.offscreen_width = mo.offscreen_height = kOffscreen;
  model_ = Model::from_xml(scene_model_xml(scene_, mo), "loco scene");
  data_ = std::make_unique<Data>(model_);
  body_ = std::make_unique<LocoBody>(model_->get());
  body_->place_standing(data_->get(), scene_.robot_x, scene_.robot_y, scene_.robot_yaw);
  mj_forward(model_->get(), data_->get());
  progress_ = std::make_unique<TaskProgress>(model_->get(), scene_);
  progress_->update(data_->get(), *body_);
  renderer_.reset();
  previous_.fill(0.0f);
  stance_m_ = kStandHeightM;
  clock_s_ = 0.0;
  steps_ = 0;
  budget_ = task.max_steps > 0 ? task.max_steps : static_cast<int>(60.0 * control_hz_);
  done_ = fallen_ = false;
  return observe();
}

StepResult LocoEnv::rejected(const std::string& reason) {
  StepResult r;
  r.rejected = true;
  r.reason = reason;
  r.done = done_;
  r.observation = observe();
  r.time_s = steps_ / control_hz_;
  return r;
}

std::optional<std::string> LocoEnv::apply_joints(const std::vector<double>& v, bool& clamped) {
  if (v.size() != kJointValues) {
    return "joint_position takes " + std::to_string(kJointValues) +
           " values (12 legs, 8 upper body, 2 grippers)";
  }
  std::array<double, kLegJoints> legs{};
  std::array<double, kUpperJoints> upper{};
  for (int i = 0; i < kLegJoints; ++i) {
    legs[i] = std::clamp(v[i], leg_joint_ranges()[i][0], leg_joint_ranges()[i][1]);
    clamped = clamped || legs[i] != v[i];
  }
  for (int i = 0; i < kUpperJoints; ++i) {
    const double x = v[kLegJoints + i];
    upper[i] = std::clamp(x, upper_joint_ranges()[i][0], upper_joint_ranges()[i][1]);
    clamped = clamped || upper[i] != x;
  }
  const double gl = v[kLegJoints + kUpperJoints], gr = v[kLegJoints + kUpperJoints + 1];
  clamped = clamped || gl < 0 || gl > 1 || gr < 0 || gr > 1;
  body_->set_leg_targets(data_->get(), legs);
  body_->set_upper_targets(data_->get(), upper);
  body_->set_grippers(data_->get(), {gl, gr});
  const int substeps = static_cast<int>(std::lround(kPhysicsHz / control_hz_));
  for (int s = 0; s < substeps; ++s) mj_step(model_->get(), data_->get());
  return std::nullopt;
}

void LocoEnv::controller_period(const LocoCommand& command) {
  GaitInputs in = read_gait_inputs(*body_, data_->get());
  in.previous = previous_;
  in.command = command_input(command);
  in.clock_s = clock_s_;
  in.stance_m = command.stance_m;
  const GaitAction a = controller_->act(gait_observation(in));
  body_->set_leg_targets(data_->get(), leg_targets(a, command.stance_m));
  for (int i = 0; i < 5; ++i) mj_step(model_->get(), data_->get());  // 250 / 50 Hz
  for (int k = 0; k < kGaitActionDim; ++k) previous_[k] = std::clamp(a[k], -1.0f, 1.0f);
  clock_s_ += 1.0 / kControllerHz;
}

std::optional<std::string> LocoEnv::apply_command(const std::vector<double>& v, bool& clamped) {
  if (v.size() != kCommandValues) {
    return "loco_command takes " + std::to_string(kCommandValues) +
           " values (forward, lateral, yaw flags, stance height, 8 upper body, 2 grippers)";
  }
  int flags[3];
  for (int k = 0; k < 3; ++k) {
    clamped = clamped || !near_flag(v[k]);
    flags[k] = static_cast<int>(std::clamp(std::round(v[k]), -1.0, 1.0));
  }
  LocoCommand c{flags[0], flags[1], flags[2], std::clamp(v[3], kMinStanceM, kMaxStanceM)};
  clamped = clamped || c.stance_m != v[3];
  stance_m_ = c.stance_m;
  std::array<double, kUpperJoints> upper{};
  for (int i = 0; i < kUpperJoints; ++i) {
    upper[i] = std::clamp(v[4 + i], upper_joint_ranges()[i][0], upper_joint_ranges()[i][1]);
    clamped = clamped || upper[i] != v[4 + i];
  }
  body_->set_upper_targets(data_->get(), upper);
  body_->set_grippers(data_->get(), {v[12], v[13]});
  clamped = clamped || v[12] < 0 || v[12] > 1 || v[13] < 0 || v[13] > 1;
  const int periods = static_cast<int>(std::lround(kControllerHz / control_hz_));
  for (int p = 0; p < periods; ++p) controller_period(c);
  return std::nullopt;
}

StepResult LocoEnv::step(const Action& action) {
  if (!data_) return rejected("call reset() first");
  if (done_) return rejected("the episode is over; call reset()");
  for (double x : action.values) {
    if (!std::isfinite(x)) return rejected("action values must be finite");
  }
  bool clamped = false;
  const auto error = task_.action_interface == ActionInterface::kLocoCommand
                         ? apply_command(action.values, clamped)
                         : apply_joints(action.values, clamped);
  if (error) return rejected(*error);
  ++steps_;
  progress_->update(data_->get(), *body_);
  fallen_ = body_->fallen(model_->get(), data_->get());
  StepResult r;
  r.clamped = clamped;
  r.control_steps = 1;
  r.success = progress_->success();
  r.failed = fallen_;
  r.truncated = !r.success && !r.failed && steps_ >= budget_;
  done_ = r.success || r.failed || r.truncated;
  r.done = done_;
  r.reward = progress_->score();
  r.time_s = steps_ / control_hz_;
  r.observation = observe();
  return r;
}

Observation LocoEnv::observe() {
  Observation obs;
  obs.instruction = task_.instruction;
  obs.time_s = steps_ / control_hz_;
  if (!data_) return obs;
  const mjData* d = data_->get();
  for (double q : body_->upper_q(d)) obs.state.push_back(q);
  for (double g : body_->grippers(d)) obs.state.push_back(g);
  const BaseState b = body_->base(d);
  obs.state.insert(obs.state.end(), {b.z, b.heading_vel[0], b.heading_vel[1], b.angular_vel[2]});
  if (options_.render) obs.images["head"] = render_camera("head", width_, height_);
  return obs;
}

Image LocoEnv::render_camera(const std::string& camera, int width, int height) {
  if (!data_) throw_invalid_argument("loco world: call reset() before rendering");
  if (camera != "head" && camera != "overview") {
    throw_invalid_argument("loco world cameras: head, overview (not '" + camera + "')");
  }
  if (width < 1 || height < 1 || width > kOffscreen || height > kOffscreen) {
    throw_invalid_argument("loco cameras render 1 to " + std::to_string(kOffscreen) + " pixels");
  }
  if (!renderer_ || renderer_->width() != width || renderer_->height() != height) {
    renderer_ = std::make_unique<Renderer>(model_, width, height);
  }
  return renderer_->render(data_->get(), camera);
}

std::array<double, 3> LocoEnv::prop_position(const Prop& prop) const {
  const int body = prop.movable ? mj_name2id(model_->get(), mjOBJ_BODY, prop.name.c_str()) : -1;
  if (body < 0) return {prop.x, prop.y, 0.0};
  const mjtNum* p = data_->get()->xpos + 3 * body;
  return {p[0], p[1], p[2]};
}

void LocoEnv::move_prop(const std::string& name, double x, double y, double z) {
  if (!data_) throw_invalid_argument("loco world: call reset() before moving props");
  if (!scene_.prop(name).movable) throw_invalid_argument("the " + name + " is fixed");
  const mjModel* m = model_->get();
  mjData* d = data_->get();
  const int joint = m->body_jntadr[mj_name2id(m, mjOBJ_BODY, name.c_str())];
  mjtNum* q = d->qpos + m->jnt_qposadr[joint];
  const double yaw = scene_.prop(name).yaw;
  const mjtNum pose[7] = {x, y, z, std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)};
  std::copy(pose, pose + 7, q);
  std::fill(d->qvel + m->jnt_dofadr[joint], d->qvel + m->jnt_dofadr[joint] + 6, 0.0);
  mj_forward(m, d);
}

std::vector<double> LocoEnv::hold_action() const {
  const mjData* d = data_->get();
  std::vector<double> a;
  if (task_.action_interface == ActionInterface::kLocoCommand) {
    a = {0.0, 0.0, 0.0, stance_m_};
  } else {
    for (double q : body_->leg_targets_now(d)) a.push_back(q);
  }
  // The servos' targets, not the measured joints: targets that follow the measured joints
  // would let the robot sag under gravity a little more every step.
  for (double q : body_->upper_targets_now(d)) a.push_back(q);
  for (double g : body_->grippers(d)) a.push_back(g);
  return a;
}

}  // namespace vla::sim::loco
