#include "vla/sim/worlds/tabletop/tabletop_env.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/tabletop/tabletop_held_out_combinations.h"
#include "vla/sim/worlds/tabletop/tabletop_instruct_families.h"
#include "vla/sim/worlds/tabletop/tabletop_instructions.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"
#include "vla/sim/worlds/tabletop/tabletop_model.h"
#include "vla/sim/worlds/tabletop/tabletop_task_source.h"

#if VLA_SIM_HAS_AUDIO
#include "vla/audio/bell_task.h"
#include "vla/audio/microphone.h"
#endif

namespace vla::sim::tabletop {
namespace {

#if VLA_SIM_HAS_AUDIO
// The microphone's room-noise seed of an episode (the same after a sound is injected).
std::uint64_t microphone_seed(std::uint64_t seed) {
  return mix_seed(seed, 0x6D6963);  // "mic"
}

audio::SoundKind sound_kind(const std::string& name) {
  std::string known;
  for (audio::SoundKind k : audio::all_sound_kinds()) {
    if (audio::to_string(k) == name) return k;
    known += (known.empty() ? "" : ", ") + audio::to_string(k);
  }
  throw_invalid_argument("unknown sound kind '" + name + "'; known: " + known);
}

// Speech is not synthesised: the microphone plays utterances of the env's speech bank.
void require_playable(audio::SoundKind kind, const audio::SpeechBank* speech) {
  if (kind != audio::SoundKind::kSpeech || speech != nullptr) return;
  throw Error(ErrorCategory::kUnsupported,
              "tabletop: playing speech needs a speech bank: `vla sounds --speech 20 --out DIR` "
              "writes DIR/speech_bank; give it to the env with --speech-bank DIR "
              "(EnvOptions::speech_bank)");
}
#endif

bool is_arm_interface(ActionInterface i) {
  return i == ActionInterface::kJointPosition || i == ActionInterface::kJointDelta ||
         i == ActionInterface::kEndEffectorDelta;
}

}  // namespace

struct TabletopEnv::Ids {
  std::array<int, kArmJoints> qpos{}, dof{}, motor{};
  int finger_qpos[2] = {0, 0};
  int finger_dof[2] = {0, 0};
  int finger_servo[2] = {0, 0};
  int tcp_site = -1;
  int overhead = -1, front = -1, wrist = -1;
  std::vector<int> object_body;  // per scene object
  std::vector<int> gripper_geoms;
};

struct TabletopEnv::Sound {
#if VLA_SIM_HAS_AUDIO
  std::unique_ptr<audio::Microphone> microphone;
  std::shared_ptr<const audio::SpeechBank> speech;  // TabletopConfig::speech_bank, else null
#endif
};

void TabletopConfig::validate() const {
  auto bad = [](const std::string& m) { throw_bad_config("tabletop config: " + m); };
  if (image_width < 8 || image_width > 1024 || image_height < 8 || image_height > 1024) {
    bad("image_width/image_height must be in [8, 1024]");
  }
  if (!(control_hz >= 10 && control_hz <= 50)) bad("control_hz must be in [10, 50]");
  if (!(physics_hz >= 200)) bad("physics_hz must be >= 200 (contacts need small steps)");
  const double ratio = physics_hz / control_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9) {
    bad("physics_hz must be a whole multiple of control_hz");
  }
  for (int i = 0; i < kArmJoints; ++i) {
    if (!(kp[i] > 0) || !(kd[i] >= 0)) bad("kp must be > 0 and kd >= 0");
  }
  if (!(max_target_step_rad > 0) || !(max_ee_step_m > 0) || !(max_ee_step_rad > 0)) {
    bad("max_target_step_rad, max_ee_step_m, max_ee_step_rad must be > 0");
  }
  if (!(max_episode_s > 1) || !(stay_s > 0) || !(bell_episode_s > 2)) {
    bad("max_episode_s must be > 1, stay_s > 0, bell_episode_s > 2");
  }
  if (!(still_tolerance_rad > 0)) bad("still_tolerance_rad must be > 0");
  if (!(audio_noise_level >= 0)) bad("audio_noise_level must be >= 0");
  if (graspables < 0) bad("graspables must be >= 0 (0 = the full scene)");
  if (privileged_state != 0 && privileged_state != 1) bad("privileged_state must be 0 or 1");
}

TabletopEnv::TabletopEnv(const TabletopConfig& config) : config_(config) {
  config_.validate();
  substeps_ = static_cast<int>(std::lround(config_.physics_hz / config_.control_hz));
  sound_ = std::make_unique<Sound>();
  if (!config_.speech_bank.empty()) {
#if VLA_SIM_HAS_AUDIO
    sound_->speech =
        std::make_shared<const audio::SpeechBank>(audio::load_speech_bank(config_.speech_bank));
#else
    throw Error(ErrorCategory::kUnsupported,
                "tabletop: a speech bank needs vla_audio (configure VLA_MODULES with audio)");
#endif
  }
}

TabletopEnv::~TabletopEnv() = default;

void TabletopEnv::build_world(std::uint64_t seed) {
  Rng rng(mix_seed(seed, 0x6C6F6F6B));  // "look"
  TabletopModelOptions options;
  options.timestep_s = 1.0 / config_.physics_hz;
  options.offscreen_width = std::max(640, config_.image_width);
  options.offscreen_height = std::max(480, config_.image_height);
  Appearance& look = options.appearance;
  look.light_pos = {rng.uniform(0.0, 0.6), rng.uniform(-0.5, 0.5), rng.uniform(1.3, 1.9)};
  const double gain = rng.uniform(0.55, 0.85), tint = rng.uniform(-0.06, 0.06);
  look.light_diffuse = {gain + tint, gain, gain - tint};
  look.ambient = rng.uniform(0.22, 0.38);
  const double wood = rng.uniform(0.85, 1.1);
  look.table_rgb = {std::clamp(0.72 * wood + rng.uniform(-0.04, 0.04), 0.0, 1.0),
                    std::clamp(0.6 * wood + rng.uniform(-0.04, 0.04), 0.0, 1.0),
                    std::clamp(0.45 * wood + rng.uniform(-0.04, 0.04), 0.0, 1.0)};

  renderer_.reset();
  extra_renderer_.reset();
  ik_.reset();
  data_.reset();
  model_ = Model::from_xml(tabletop_model_xml(scene_, options), "<tabletop world>");
  data_ = std::make_unique<Data>(model_);
  ik_ = std::make_unique<ArmIk>(model_);
  const mjModel* m = model_->get();

  ids_ = std::make_unique<Ids>();
  for (int i = 0; i < kArmJoints; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, arm_spec().names[static_cast<std::size_t>(i)]);
    ids_->qpos[i] = m->jnt_qposadr[j];
    ids_->dof[i] = m->jnt_dofadr[j];
    ids_->motor[i] = model_->actuator_id(arm_motor_name(i));
  }
  const char* fingers[2] = {kFingerLeftJoint, kFingerRightJoint};
  for (int f = 0; f < 2; ++f) {
    const int j = mj_name2id(m, mjOBJ_JOINT, fingers[f]);
    ids_->finger_qpos[f] = m->jnt_qposadr[j];
    ids_->finger_dof[f] = m->jnt_dofadr[j];
    ids_->finger_servo[f] = model_->actuator_id(std::string(fingers[f]) + "_servo");
  }
  ids_->tcp_site = mj_name2id(m, mjOBJ_SITE, kTcpSite);
  ids_->overhead = model_->camera_id(kOverheadCamera);
  ids_->front = model_->camera_id(kFrontCamera);
  ids_->wrist = model_->camera_id(kWristCamera);
  for (const auto& o : scene_.objects) ids_->object_body.push_back(model_->body_id(o.name));
  for (const char* g : {kFingerLeftGeom, kFingerRightGeom, kPalmGeom, kWristGeom}) {
    ids_->gripper_geoms.push_back(model_->geom_id(g));
  }
  if (config_.render) {
    renderer_ = std::make_unique<Renderer>(model_, config_.image_width, config_.image_height);
  }

  // Home: the grasp point above the middle of the workspace, tool down (solved once; the arm
  // is the same in every episode).
  if (home_ == JointVector{}) {
    Pose p;
    p.pos = {0.25, 0.0, 0.25};
    p.mat = top_down(std::numbers::pi / 2);
    JointVector guess;
    std::copy(arm_spec().home.begin(), arm_spec().home.end(), guess.begin());
    home_ = ik_->solve(p, guess).q;
  }
}

Observation TabletopEnv::reset(std::uint64_t seed, const TaskSpec& task) {
  const std::string family = task.target.empty() ? "pick_place" : task.target;
  const auto& families = task_families();
  if (std::find(families.begin(), families.end(), family) == families.end() &&
      !is_instruct_family(family)) {
    std::string known;
    for (const auto& f : families) known += (known.empty() ? "" : ", ") + f;
    throw_invalid_argument("tabletop: unknown task family '" + family + "'; known: " + known);
  }
  if (!is_arm_interface(task.action_interface)) {
    throw_invalid_argument("tabletop: action interface '" + to_string(task.action_interface) +
                           "' is not an arm interface (joint_position, joint_delta, ee_delta)");
  }
  scene_ = episode_scene(seed, family,
                         config_.graspables);  // held-out (kind, colour) pairs only in novel_combo
  const bool held_out = task.held_out_instructions || config_.held_out_instructions;
  TabletopTask t = make_task(scene_, family, seed, held_out);
  if (!task.instruction.empty()) t.instruction = task.instruction;
  if (task.sounds && !t.requires_bell) {
    throw_invalid_argument("tabletop: a sound track was given for the '" + family +
                           "' family, which has no microphone (only the bell family hears)");
  }
  spec_ = task;
  spec_.target = family;
  return start_episode(seed, std::move(t), task.action_interface);
}

Observation TabletopEnv::reset(std::uint64_t seed, const TabletopTask& task,
                               ActionInterface interface) {
  if (!is_arm_interface(interface)) {
    throw_invalid_argument("tabletop: action interface '" + to_string(interface) +
                           "' is not an arm interface");
  }
  scene_ = episode_scene(seed, task.family, config_.graspables);
  for (const TaskStep& s : task.steps) {
    for (const std::string& name : {s.object, s.target}) {
      if (!name.empty() && scene_.index_of(name) < 0) {
        throw_invalid_argument("tabletop task: no object '" + name + "' in the scene of seed " +
                               std::to_string(seed));
      }
    }
  }
  spec_ = TaskSpec{};
  spec_.target = task.family;
  spec_.instruction = task.instruction;
  spec_.action_interface = interface;
  return start_episode(seed, task, interface);
}

Observation TabletopEnv::start_episode(std::uint64_t seed, TabletopTask task,
                                       ActionInterface interface) {
  seed_ = seed;
  task_ = std::move(task);
  spec_.instruction = task_.instruction;
  spec_.action_interface = interface;
  build_world(seed);
  const mjModel* m = model_->get();
  mjData* d = data_->get();
  mj_resetData(m, d);
  for (int i = 0; i < kArmJoints; ++i) d->qpos[ids_->qpos[i]] = home_[i];
  finger_target_ = arm_spec().max_opening / 2;
  for (int f = 0; f < 2; ++f) d->qpos[ids_->finger_qpos[f]] = finger_target_;
  target_ = home_;
  mj_forward(m, d);
  // Let the objects settle onto the table before the first observation.
  for (int s = 0; s < 100; ++s) physics_step(home_, JointVector{}, finger_target_);
  d->time = 0.0;
  mj_forward(m, d);

  start_q_ = joint_positions();
  start_pos_.clear();
  for (int b : ids_->object_body) {
    start_pos_.push_back({d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]});
  }
  active_steps_ = task_.steps;
  bell_time_s_ = -1.0;
  double episode_s = config_.max_episode_s;
  if (task_.requires_bell) {
    plan_sound(seed);
    if (bell_time_s_ < 0) active_steps_ = {TaskStep{"stay", "", "", {1.0, 0.0}, 0.0}};
    episode_s = std::max(episode_s, config_.bell_episode_s);
  } else {
#if VLA_SIM_HAS_AUDIO
    sound_->microphone.reset();
#endif
  }
  step_done_.assign(active_steps_.size(), false);
  max_steps_ = static_cast<int>(std::lround(episode_s * config_.control_hz));
  if (spec_.max_steps > 0) max_steps_ = spec_.max_steps;  // the task's own budget
  steps_ = 0;
  moved_ = false;
  success_ = false;
  done_ = false;
  progress_ = Progress{};
  track_progress();
  return observe();
}

// The bell family's sound track: the task's explicit one (TaskSpec::sounds), else the seed's
// plan (plan_bell_episode); sets bell_time_s_ (the first bell's onset, -1 without one).
void TabletopEnv::plan_sound(std::uint64_t seed) {
#if VLA_SIM_HAS_AUDIO
  std::vector<audio::SoundEvent> events;
  bell_time_s_ = -1.0;
  if (spec_.sounds) {
    for (const SoundCue& c : *spec_.sounds) {
      if (!std::isfinite(c.start_s) || c.start_s < 0 || !(c.gain > 0 && c.gain <= 1)) {
        throw_invalid_argument(
            "tabletop: a sound starts at a finite time >= 0 with a gain in "
            "(0, 1]; got start " +
            std::to_string(c.start_s) + " s, gain " + std::to_string(c.gain));
      }
      const audio::SoundKind kind = sound_kind(c.kind);
      require_playable(kind, sound_->speech.get());
      events.push_back({kind, c.start_s, c.seed, static_cast<float>(c.gain)});
      if (kind == audio::SoundKind::kBell && (bell_time_s_ < 0 || c.start_s < bell_time_s_)) {
        bell_time_s_ = c.start_s;
      }
    }
    std::stable_sort(events.begin(), events.end(),
                     [](const auto& a, const auto& b) { return a.start_s < b.start_s; });
  } else {
    audio::BellEpisodePlan plan =
        audio::plan_bell_episode(mix_seed(seed, 0x62656C6C), config_.bell_episode_s);  // "bell"
    events = std::move(plan.events);
    bell_time_s_ = plan.positive ? plan.bell_time_s : -1.0;
  }
  sound_->microphone = std::make_unique<audio::Microphone>(microphone_seed(seed), std::move(events),
                                                           config_.audio_noise_level, 1.0,
                                                           audio::kSampleRate, sound_->speech);
#else
  (void)seed;
  throw Error(ErrorCategory::kInvalidArgument,
              "tabletop: the bell family needs vla_audio (configure VLA_MODULES with audio)");
#endif
}

void TabletopEnv::inject_sound(const std::string& kind, double gain) {
#if VLA_SIM_HAS_AUDIO
  if (!sound_->microphone) {
    throw Error(ErrorCategory::kUnsupported,
                "tabletop: this episode (family '" + task_.family +
                    "') has no microphone; only bell-family episodes hear sounds (start one "
                    "with target 'bell')");
  }
  if (!(gain > 0 && gain <= 1)) {
    throw_invalid_argument("sound gain must be in (0, 1], got " + std::to_string(gain));
  }
  const audio::SoundKind k = sound_kind(kind);
  require_playable(k, sound_->speech.get());
  const double t = time_s();
  std::vector<audio::SoundEvent> events = sound_->microphone->events();
  const auto n = static_cast<std::uint64_t>(events.size());
  events.push_back({k, t, mix_seed(seed_, 0x696E6A00 + n), static_cast<float>(gain)});  // "inj"
  sound_->microphone = std::make_unique<audio::Microphone>(
      microphone_seed(seed_), std::move(events), config_.audio_noise_level, 1.0, audio::kSampleRate,
      sound_->speech);
  if (k != audio::SoundKind::kBell || done_) return;
  if (bell_time_s_ < 0) {  // a negative episode: now the task is to be done
    active_steps_ = task_.steps;
    step_done_.assign(active_steps_.size(), false);  // (it has not moved: it is not over)
  }
  if (bell_time_s_ < 0 || bell_time_s_ > t) bell_time_s_ = t;
#else
  Env::inject_sound(kind, gain);
#endif
}

JointVector TabletopEnv::joint_positions() const {
  JointVector q{};
  for (int i = 0; i < kArmJoints; ++i) q[i] = data_->get()->qpos[ids_->qpos[i]];
  return q;
}

JointVector TabletopEnv::joint_velocities() const {
  JointVector v{};
  for (int i = 0; i < kArmJoints; ++i) v[i] = data_->get()->qvel[ids_->dof[i]];
  return v;
}

double TabletopEnv::gripper_command() const {
  return finger_target_ / (arm_spec().max_opening / 2);
}

std::vector<std::array<double, 3>> TabletopEnv::arm_points() const {
  const mjModel* m = model_->get();
  const mjData* d = data_->get();
  std::vector<std::array<double, 3>> out;
  for (const char* body : {"arm_base", "link1", "link2", "link3", "link4", "link5", "link6"}) {
    const int id = mj_name2id(m, mjOBJ_BODY, body);
    if (id >= 0) out.push_back({d->xpos[3 * id], d->xpos[3 * id + 1], d->xpos[3 * id + 2]});
  }
  out.push_back(tcp_pose().pos);
  return out;
}

double TabletopEnv::gripper_opening() const {
  const mjData* d = data_->get();
  return d->qpos[ids_->finger_qpos[0]] + d->qpos[ids_->finger_qpos[1]];
}

double TabletopEnv::time_s() const {
  return data_->get()->time;
}

Pose TabletopEnv::tcp_pose() const {
  const mjData* d = data_->get();
  Pose p;
  const int s = ids_->tcp_site;
  std::copy(d->site_xpos + 3 * s, d->site_xpos + 3 * s + 3, p.pos.begin());
  std::copy(d->site_xmat + 9 * s, d->site_xmat + 9 * s + 9, p.mat.begin());
  return p;
}

bool TabletopEnv::gripper_touches(const std::string& name) const {
  const int index = scene_.index_of(name);
  if (index < 0) return false;
  const int body = ids_->object_body[static_cast<std::size_t>(index)];
  const mjModel* m = model_->get();
  const mjData* d = data_->get();
  auto is_gripper = [&](int g) {
    return std::find(ids_->gripper_geoms.begin(), ids_->gripper_geoms.end(), g) !=
           ids_->gripper_geoms.end();
  };
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if ((is_gripper(c.geom1) && m->geom_bodyid[c.geom2] == body) ||
        (is_gripper(c.geom2) && m->geom_bodyid[c.geom1] == body)) {
      return true;
    }
  }
  return false;
}

ObjectState TabletopEnv::object_state(const std::string& name) const {
  const int index = scene_.index_of(name);
  if (index < 0) throw_invalid_argument("tabletop: no object '" + name + "' in the scene");
  const auto i = static_cast<std::size_t>(index);
  const mjData* d = data_->get();
  const int b = ids_->object_body[i];
  ObjectState s;
  s.spec = &scene_.objects[i];
  std::copy(d->xpos + 3 * b, d->xpos + 3 * b + 3, s.pos.begin());
  std::copy(d->xmat + 9 * b, d->xmat + 9 * b + 9, s.mat.begin());
  s.start = start_pos_[i];
  s.touched_by_gripper = gripper_touches(name);
  return s;
}

void TabletopEnv::track_progress() {
  if (active_steps_.empty() || active_steps_.front().object.empty()) return;
  const ObjectState object = object_state(active_steps_.front().object);
  const Pose tcp = tcp_pose();
  const double d = std::hypot(tcp.pos[0] - object.pos[0], tcp.pos[1] - object.pos[1],
                              tcp.pos[2] - object.pos[2]);
  progress_.closest_m = progress_.closest_m < 0 ? d : std::min(progress_.closest_m, d);
  if (object.touched_by_gripper) {
    progress_.lift_m = std::max(progress_.lift_m, object.pos[2] - object.start[2]);
  }
}

std::vector<double> TabletopEnv::privileged_state_values() const {
  std::vector<double> out(kPrivilegedStateDim, 0.0);
  if (active_steps_.empty() || active_steps_.front().object.empty()) return out;
  const TaskStep& step = active_steps_.front();
  const ObjectState object = object_state(step.object);
  std::copy(object.pos.begin(), object.pos.end(), out.begin());
  // The yaw as the body x axis's heading, (cos, sin): column 0 of the row-major mat, in the
  // table plane, normalized.
  const double h = std::max(std::hypot(object.mat[0], object.mat[3]), 1e-12);
  out[3] = object.mat[0] / h;
  out[4] = object.mat[3] / h;
  if (!step.target.empty()) {
    const ObjectState target = object_state(step.target);
    std::copy(target.pos.begin(), target.pos.end(), out.begin() + 5);
  }
  return out;
}

bool TabletopEnv::step_holds(std::size_t k) const {
  const TaskStep& s = active_steps_.at(k);
  if (s.verb == "stay") return !moved_;
  const ObjectState object = object_state(s.object);
  if (s.verb == "pick_place") return is_inside(object, object_state(s.target));
  if (s.verb == "stack") return is_stacked(object, object_state(s.target));
  if (s.verb == "push") return is_pushed(object, s.push_dir, s.push_m);
  return false;
}

void TabletopEnv::physics_step(const JointVector& q_set, const JointVector& qd_set, double finger) {
  const mjModel* m = model_->get();
  mjData* d = data_->get();
  mj_step1(m, d);  // positions, velocities and the bias forces of this state
  for (int i = 0; i < kArmJoints; ++i) {
    const double q = d->qpos[ids_->qpos[i]], qd = d->qvel[ids_->dof[i]];
    d->ctrl[ids_->motor[i]] = config_.kp[i] * (q_set[i] - q) + config_.kd[i] * (qd_set[i] - qd) +
                              d->qfrc_bias[ids_->dof[i]];
  }
  for (int f = 0; f < 2; ++f) d->ctrl[ids_->finger_servo[f]] = finger;
  mj_step2(m, d);
}

std::vector<double> TabletopEnv::joint_delta_action(const JointVector& target, double s) const {
  const JointVector q = joint_positions();
  std::vector<double> out(kArmJoints + 1);
  for (int i = 0; i < kArmJoints; ++i) out[i] = target[i] - q[i];
  out[kArmJoints] = s;
  return out;
}

std::vector<double> TabletopEnv::ee_delta_action(const JointVector& target, double s) const {
  const Pose now = ik_->forward(joint_positions());
  const Pose goal = ik_->forward(target);
  const auto rot = rotation_error(now.mat, goal.mat);
  return {goal.pos[0] - now.pos[0],
          goal.pos[1] - now.pos[1],
          goal.pos[2] - now.pos[2],
          rot[0],
          rot[1],
          rot[2],
          s};
}

StepResult TabletopEnv::step(const Action& action) {
  auto rejected = [&](const std::string& reason) {
    StepResult r;
    if (!done_) ++steps_;
    const bool truncated = !done_ && steps_ >= max_steps_;
    done_ = done_ || truncated;
    r.observation = observe();
    r.done = done_;
    r.rejected = true;
    r.reason = reason;
    r.success = success_;
    r.truncated = truncated;
    r.time_s = time_s();
    return r;
  };
  if (done_) return rejected("the episode is over; call reset()");
  const std::size_t n = kArmJoints + 1;
  if (action.values.size() != n) {
    return rejected(to_string(spec_.action_interface) + " action needs " + std::to_string(n) +
                    " values, got " + std::to_string(action.values.size()));
  }
  for (double v : action.values) {
    if (!std::isfinite(v)) return rejected("action values must be finite");
  }
  const ArmSpec& arm = arm_spec();
  const JointVector q = joint_positions();
  JointVector target{};
  bool clamped = false;
  const double s_raw = action.values[kArmJoints];
  const double s = std::clamp(s_raw, 0.0, 1.0);
  clamped = clamped || s != s_raw;
  switch (spec_.action_interface) {
    case ActionInterface::kJointPosition:
      for (int i = 0; i < kArmJoints; ++i) target[i] = action.values[i];
      break;
    case ActionInterface::kJointDelta:
      for (int i = 0; i < kArmJoints; ++i) target[i] = q[i] + action.values[i];
      break;
    case ActionInterface::kEndEffectorDelta: {
      std::array<double, 3> dp = {action.values[0], action.values[1], action.values[2]};
      std::array<double, 3> dr = {action.values[3], action.values[4], action.values[5]};
      const double pn = std::sqrt(dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]);
      const double rn = std::sqrt(dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]);
      if (pn > config_.max_ee_step_m) {
        for (double& v : dp) v *= config_.max_ee_step_m / pn;
        clamped = true;
      }
      if (rn > config_.max_ee_step_rad) {
        for (double& v : dr) v *= config_.max_ee_step_rad / rn;
        clamped = true;
      }
      const IkResult ik = ik_->solve(offset_pose(ik_->forward(q), dp, dr), q);
      target = ik.q;  // the closest the solver got when it did not converge
      break;
    }
    default:
      return rejected("tabletop takes joint_position, joint_delta or ee_delta actions");
  }
  for (int i = 0; i < kArmJoints; ++i) {
    const double lo = std::max(arm.lower[i], q[i] - config_.max_target_step_rad);
    const double hi = std::min(arm.upper[i], q[i] + config_.max_target_step_rad);
    const double t = std::clamp(target[i], lo, hi);
    clamped = clamped || t != target[i];
    target[i] = t;
  }

  // First-order hold: the set-point slides from the previous target to the new one.
  const JointVector from = target_;
  const double period = 1.0 / config_.control_hz;
  JointVector velocity{};
  for (int i = 0; i < kArmJoints; ++i) velocity[i] = (target[i] - from[i]) / period;
  const double finger = s * arm.max_opening / 2;
  for (int k = 1; k <= substeps_; ++k) {
    const double a = static_cast<double>(k) / substeps_;
    JointVector set{};
    for (int i = 0; i < kArmJoints; ++i) set[i] = from[i] + a * (target[i] - from[i]);
    physics_step(set, velocity, finger);
  }
  target_ = target;
  finger_target_ = finger;
  return finish_step(clamped);
}

StepResult TabletopEnv::finish_step(bool clamped) {
  mj_forward(model_->get(), data_->get());
  ++steps_;
  const double t = time_s();
  const JointVector q = joint_positions();
  for (int i = 0; i < kArmJoints; ++i) {
    moved_ = moved_ || std::abs(q[i] - start_q_[i]) > config_.still_tolerance_rad;
  }
  track_progress();
  bool failed = false;
  const bool stay_only = std::all_of(active_steps_.begin(), active_steps_.end(),
                                     [](const TaskStep& s) { return s.verb == "stay"; });
  if (stay_only) {
    const double needed = task_.requires_bell ? config_.bell_episode_s : config_.stay_s;
    failed = moved_;
    success_ = !moved_ && t >= needed - 1e-9;
  } else {
    if (bell_time_s_ >= 0 && moved_ && t < bell_time_s_) failed = true;  // moved before the bell
    // Steps complete in order; success needs every detector to hold at once.
    bool all = true;
    for (std::size_t k = 0; k < active_steps_.size(); ++k) {
      const bool holds = step_holds(k);
      if (holds && (k == 0 || step_done_[k - 1])) step_done_[k] = true;
      all = all && step_done_[k] && holds;
    }
    success_ = !failed && all;
  }
  const bool truncated = !success_ && !failed && steps_ >= max_steps_;
  done_ = success_ || failed || truncated;
  StepResult result;
  result.observation = observe();
  result.reward = success_ ? 1.0 : 0.0;
  result.done = done_;
  result.success = success_;
  result.failed = failed;
  result.truncated = truncated;
  result.clamped = clamped;
  result.control_steps = 1;
  result.time_s = t;
  return result;
}

Observation TabletopEnv::observe() {
  Observation obs;
  const JointVector q = joint_positions();
  obs.state.assign(q.begin(), q.end());
  obs.state.push_back(gripper_opening());
  if (config_.privileged_state) {
    const std::vector<double> extra = privileged_state_values();
    obs.state.insert(obs.state.end(), extra.begin(), extra.end());
  }
  obs.instruction = task_.instruction;
  obs.time_s = time_s();
#if VLA_SIM_HAS_AUDIO
  if (sound_->microphone) obs.audio = sound_->microphone->window(obs.time_s);
#endif
  if (!renderer_) return obs;
  mjData* d = data_->get();
  obs.images[kOverheadCamera] = renderer_->render(d, ids_->overhead);
  obs.images[kFrontCamera] = renderer_->render(d, ids_->front);
  if (config_.wrist_camera) obs.images[kWristCamera] = renderer_->render(d, ids_->wrist);
  return obs;
}

Image TabletopEnv::render_camera(const std::string& camera, int width, int height) {
  if (!extra_renderer_ || extra_renderer_->width() != width ||
      extra_renderer_->height() != height) {
    extra_renderer_ = std::make_unique<Renderer>(model_, width, height);
  }
  return extra_renderer_->render(data_->get(), camera);
}

AudioClip TabletopEnv::episode_audio() const {
#if VLA_SIM_HAS_AUDIO
  if (sound_->microphone) return sound_->microphone->render(time_s());
#endif
  return AudioClip{};
}

const TabletopEnv& as_tabletop(const Env& env) {
  const auto* t = dynamic_cast<const TabletopEnv*>(&env);
  if (!t) throw Error(ErrorCategory::kInternal, "tabletop world: the env was not made by tabletop");
  return *t;
}

}  // namespace vla::sim::tabletop
