// World: what the layers above sim (record, train, eval, runtime, serve, ros2) know about a
// simulated world — its tasks, instructions, observation and action features, how to make its
// env and its scripted experts, its success rule, its label mirror and the scene data a user
// interface draws. Each world implements it in sim/worlds/<world>/<world>_world.cpp; the
// registry (registry.h) lists them. Above sim no file names a particular world: they take a
// `const World&` and the `Env` it makes.
//
// Contract: a World is immutable and shared by threads (the registry hands out one instance per
// world). Every method that takes an `Env&` must be given an env this world made; it reads the
// world's privileged state through it (experts, success, scene), so it is not thread-safe with
// respect to that env, as the env itself is not.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vla/core/image.h"
#include "vla/sim/benchmark_suite.h"
#include "vla/sim/env.h"
#include "vla/sim/paraphrase_split.h"

namespace vla::sim {

class Recording;  // sim/recording.h
class RlTask;     // sim/rl_task.h
struct RlOptions;

struct CameraFeature {
  std::string name;           // Observation::images key
  int width = 0, height = 0;  // default size (EnvOptions can change it)
  int channels = 3;           // 1: 8-bit depth
  bool optional = false;      // rendered only when EnvOptions::extra_cameras names it
};

// One action interface a world takes, with its value layout and limits. Values beyond
// min/max are clamped or rejected by the world (see its env); max_rate and max_rate_change
// are what the world's actuators can follow (units per second, per second squared).
struct ActionSpace {
  ActionInterface interface = ActionInterface::kTwist;
  std::vector<std::string> names;  // per value ("v", "omega"); text commands: their parameters
  std::vector<double> min, max;
  std::vector<double> max_rate;
  std::vector<double> max_rate_change;
  int dim() const { return static_cast<int>(names.size()); }
};

struct Features {
  std::vector<CameraFeature> cameras;
  std::vector<std::string> state;  // Observation::state, in order
  bool audio = false;              // Observation::audio carries the microphone
  // The interfaces the world takes; the first is the one a runtime drives control step by step.
  std::vector<ActionSpace> actions;

  // The space of `interface`; throws vla::Error (invalid argument) listing the ones there are.
  const ActionSpace& action(ActionInterface interface) const;
  bool takes(ActionInterface interface) const;
};

struct EnvOptions {
  int image_width = 0, image_height = 0;      // every camera's size; 0 = the world's default
  bool render = true;                         // false: no images (fast rollouts, on-demand renders)
  std::vector<std::string> extra_cameras;     // optional cameras to render ("front_depth", "wrist")
  double control_hz = 0.0, physics_hz = 0.0;  // 0 = the world's default
  int max_steps = 0;  // step budget of the continuous interfaces; 0 = the world's default
  // World-specific settings by name, over the world's defaults (nav: "max_command_steps";
  // tabletop: "bell_episode_s"; see each world's make_env). make_env refuses a name the world
  // does not know, listing the ones it does.
  std::map<std::string, double> settings;
  // Worlds that hear (Features::audio): a speech bank directory (audio/speech_bank.h; `vla
  // sounds --speech N --out DIR` writes DIR/speech_bank) whose utterances the microphone plays
  // for "speech" sounds. Empty = the world cannot play speech (it refuses it, saying a bank is
  // needed).
  std::string speech_bank;
  // Worlds whose first interface is walked by a learned low-level controller (loco: the LMO,
  // `vla train --task loco --recipe lmo` writes it): that controller's actor.safetensors. Empty
  // = the world's default (loco: none; it then takes joint positions only, and says so).
  std::string controller;
};

// A scripted expert: from the env's privileged state, the next action. May keep a plan made
// at its first call after a reset (one expert per episode).
class Expert {
 public:
  virtual ~Expert() = default;
  virtual Action next(const Env& env) = 0;
};

// Runs a text command (seed 001's JSON) as continuous control steps, so a runtime can pace,
// watch and abort it (the env's own text interface runs a whole command in one step).
class CommandRunner {
 public:
  virtual ~CommandRunner() = default;
  // Parses and starts `text` from the env's state. Never throws on bad text: returns why it
  // was refused, or "" when it started.
  virtual std::string start(const std::string& text, const Env& env) = 0;
  // The started command is the seed's stop ("move 0"): the robot says it has arrived.
  virtual bool is_stop() const = 0;
  // The next control step's action in the world's first (continuous) interface.
  virtual Action next(const Env& env) = 0;
  virtual bool finished() const = 0;
  // Robot seconds after which a command still running is cut off.
  virtual double max_duration_s() const = 0;
};

// Turns actions of another interface the world takes into actions of its first one (the one a
// runtime drives control step by step), from the measured state alone — no env: an operator's
// end-effector deltas (teleop) reach a robot that applies joint positions, simulated or not.
// One per user (it may keep solver scratch); not thread-safe.
class ActionConverter {
 public:
  virtual ~ActionConverter() = default;
  // `actions`: one per control period, applied in order starting from `state`
  // (Observation::state). Returns as many actions of the first interface. Throws vla::Error
  // (invalid argument) on a wrong action or state size or non-finite values.
  virtual std::vector<std::vector<double>> convert(const std::vector<std::vector<double>>& actions,
                                                   const std::vector<double>& state) = 0;
};

// How close "arrived" is, for worlds whose success is reaching a target (closed-loop eval).
struct ArrivalTolerance {
  double radius_m = 0.6;
  double facing_deg = 20.0;
};

// An episode's end judged by the world's success rule from privileged state.
// A stage of a task the episode reached or not, for partial credit and diagnosis ("reached",
// "grasped", "placed"): `value` is the measure it was judged on (world-defined, e.g. the closest
// approach in m).
struct Subgoal {
  std::string name;
  bool done = false;
  double value = 0.0;
};

struct Judgement {
  bool success = false;           // the task is done (nav: at the named target, facing it)
  std::vector<Subgoal> subgoals;  // in task order; empty where a world defines none
  std::string other_target;       // it ended at another target instead, else ""
  double goal_distance_m = 0.0, goal_bearing_deg = 0.0;  // worlds with a goal place; else 0
};

// The robot's motion, for runtime status and the safety layer's workspace check.
struct Motion {
  std::vector<double> position;  // workspace coordinates (nav: x, y m)
  std::vector<double> velocity;  // nav: v m/s, omega rad/s
  bool at_rest = true;
};

// Where the robot and its goal are, for per-step traces; zeros where a world has no such notion.
struct TracePoint {
  double x = 0.0, y = 0.0, yaw = 0.0;  // the robot's last recorded planar pose (m, rad)
  bool goal_visible = false;
  double goal_distance_m = 0.0, goal_bearing_rad = 0.0;
};

struct Workspace {
  std::vector<double> min, max;  // on Motion::position; empty = unbounded
};

// Left-right mirror of training labels (train's hflip): what a label becomes when the images
// are mirrored.
class LabelMirror {
 public:
  virtual ~LabelMirror() = default;
  // The text-command label of the mirrored image; nullopt when the label cannot be mirrored
  // (the example must then stay unmirrored).
  virtual std::optional<std::string> mirror_command(const std::string& label) const = 0;
};

class World {
 public:
  virtual ~World() = default;

  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  // Task targets (nav: objects; tabletop: task families), in the order the recorders cycle
  // through them.
  virtual std::vector<std::string> targets() const = 0;
  // The target of an episode nobody named one for (vla serve, SimRobot); the first by default.
  virtual std::string default_target() const { return targets().front(); }
  // Throws vla::Error (invalid argument) naming the target and listing the known ones.
  void check_target(const std::string& target) const;
  // Throws vla::Error (invalid argument) naming a camera that is not one of the world's
  // optional cameras and listing those there are.
  void check_optional_cameras(const std::vector<std::string>& cameras) const;
  // The cameras an env renders with these optional cameras asked for (EnvOptions::extra_cameras):
  // every camera that is not optional and the optional ones named, in features() order, at the
  // sizes features() gives. Names that are not optional cameras are ignored here (check them
  // with check_optional_cameras).
  std::vector<CameraFeature> rendered_cameras(const std::vector<std::string>& extra_cameras) const;
  virtual std::vector<std::string> instructions(const std::string& target,
                                                InstructionSplit split) const = 0;
  virtual const Features& features() const = 0;

  virtual std::unique_ptr<Env> make_env(const EnvOptions& options) const = 0;
  // Throws vla::Error (invalid argument) when the world has no expert for `interface`.
  virtual std::unique_ptr<Expert> make_expert(ActionInterface interface) const = 0;
  // The expert acting as if its start cue had already come (tabletop bell: it does the task at
  // once, without waiting for the bell, in episodes without a bell too). The base of cue-gated
  // baselines (a detector decides when to hand over to it) and of an impatient policy that
  // the false-start metric must catch. Default: make_expert (worlds without cues).
  virtual std::unique_ptr<Expert> make_uncued_expert(ActionInterface interface) const {
    return make_expert(interface);
  }
  // nullptr when the world takes no text commands.
  virtual std::unique_ptr<CommandRunner> make_command_runner() const { return nullptr; }
  // nullptr when the world cannot turn `from` actions into its first interface's (or `from`
  // is the first interface).
  virtual std::unique_ptr<ActionConverter> make_action_converter(ActionInterface from) const {
    return nullptr;
  }
  // Where the robot would be after each row of `rows` — actions of the first interface, `dt_s`
  // apart, applied from the env's current state — as world-frame points [x, y, z] in metres:
  // nav the base (z = 0), an arm its tool. For drawing a chunk's predicted path (the console's
  // map); empty where the world cannot say.
  virtual std::vector<std::array<double, 3>> predicted_path(
      const Env& env, const std::vector<std::vector<double>>& rows, double dt_s) const {
    return {};
  }

  // The success rule. Worlds without a goal place ignore `tolerance`.
  virtual Judgement judge(const Env& env, const ArrivalTolerance& tolerance) const = 0;
  // The rule in words, for reports ("stopped within 0.6 m of the named target facing it ...").
  virtual std::string success_rule(const ArrivalTolerance& tolerance) const {
    return "the " + name() + " world's success test holds";
  }
  virtual Motion motion(const Env& env) const = 0;
  virtual Workspace workspace(const Env& env) const { return {}; }
  // The action that keeps the robot where it is (twist: zeros; arm: its current joints).
  virtual std::vector<double> hold_action(const Env& env) const = 0;

  // Scene data for user interfaces: JSON the web UI draws (web/app.js drawScene: "world",
  // "bounds" or "room"/"ward", "walls", "objects", "path", "pose", "links", "target").
  virtual nlohmann::json scene(const Env& env) const = 0;
  // The episode's scene name (nav: the room), for reports.
  virtual std::string scene_name(const Env& env) const { return ""; }
  // A picture of the scene for reports and GIFs; empty when the world has none.
  virtual Image map_image(const Env& env, double pixels_per_metre) const { return {}; }
  virtual TracePoint trace_point(const Env& env) const { return {}; }
  // Extra views for people (`vla sim --save-frames`): cameras that are not observations (nav:
  // the chase camera), each rendered at the size given; none by default.
  virtual std::vector<CameraFeature> views() const { return {}; }
  // The episode as a person reads it, after reset: one line each (nav: the room and the
  // target; tabletop: the task's steps and the bell). The instruction is printed by the caller.
  virtual std::vector<std::string> describe_episode(const Env& env) const { return {}; }
  // One line of progress after `result` (nav: the command and the distance to the goal;
  // tabletop: steps done); "" when the world has nothing to add to the result's typed fields.
  virtual std::string describe_step(const Env& env, const Action& action,
                                    const StepResult& result) const {
    return "";
  }
  // Puts the robot where a recorded Observation::state says, without stepping (nav: x, y, yaw,
  // at rest), so a recorded episode's labels can be checked against the expert at each
  // recorded state (DAgger) and recorded states replayed. False, changing nothing, when the
  // world cannot (the default) or the state cannot be taken (outside the room, in contact).
  virtual bool place(Env& env, const std::vector<double>& state) const { return false; }
  // The episode's sound track so far (worlds with Features::audio); empty otherwise.
  virtual AudioClip episode_audio(const Env& env) const { return {}; }
  // nullptr when labels cannot be mirrored.
  virtual const LabelMirror* mirror() const { return nullptr; }
  // Closed-loop benchmark suites (benchmark_suite.h; tabletop: "instruct"); none by default.
  virtual std::vector<std::string> suites() const { return {}; }
  // The suite's templates and episodes. Throws vla::Error (invalid argument) naming the suites
  // there are when the world has no suite `name`.
  virtual BenchmarkSuite suite(const std::string& name, const SuiteRequest& request) const;
  // Reinforcement-learning tasks (rl_task.h) the world offers, by name (loco: "lmo", the
  // low-level locomotion controller, and "velocity", its baseline); none by default.
  virtual std::vector<std::string> rl_tasks() const { return {}; }
  // Throws vla::Error (invalid argument) naming the tasks there are when the world has no task
  // `name`, or naming a setting the task does not know.
  virtual std::unique_ptr<RlTask> make_rl_task(const std::string& name,
                                               const RlOptions& options) const;
  // How the recorders (collect/) store this world's episodes and which dataset generators it
  // has. Default: plain episodes (images, state, the expert's action values or text).
  virtual const Recording& recording() const;

  // Joint-space robots, as a ROS 2 driver sees them (sensor_msgs/JointState out,
  // trajectory_msgs/JointTrajectory in): the joints' names, whose positions are the first
  // values of Observation::state in this order. Default: the state's names when the world's
  // first interface is kJointPosition or kJointDelta, else none (nav's base takes twists).
  virtual std::vector<std::string> joint_names() const {
    const auto& a = features().actions;
    const bool joints = !a.empty() && (a.front().interface == ActionInterface::kJointPosition ||
                                       a.front().interface == ActionInterface::kJointDelta);
    return joints ? features().state : std::vector<std::string>{};
  }
  // The action of the world's first interface that moves the joints to `positions` (state
  // units, joint_names() order) from the measured `state` (at least as many values). Default:
  // the positions themselves (kJointPosition) or positions − state (kJointDelta); only called
  // on worlds with joint_names().
  virtual std::vector<double> joint_action(const std::vector<double>& positions,
                                           const std::vector<double>& state) const {
    const auto& a = features().actions;
    if (a.empty() || a.front().interface != ActionInterface::kJointDelta) return positions;
    std::vector<double> delta(positions.size());
    for (std::size_t i = 0; i < positions.size() && i < state.size(); ++i) {
      delta[i] = positions[i] - state[i];
    }
    return delta;
  }
};

}  // namespace vla::sim
