// Env: the simulator interface every world implements (reset → Observation, step → StepResult).
//
// An Env owns its MuJoCo state and its renderer (one GL context per env), so several envs can
// run in one process; it is not thread-safe (one env per thread). The same seed and the same
// action sequence give bit-identical observations.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vla/core/observation.h"

namespace vla::sim {

// How a policy drives the robot. Chosen per task; a world rejects interfaces it does not
// support at reset (the arm worlds take the joint and end-effector ones, nav the first two).
enum class ActionInterface {
  kJsonCommand,  // seed-001 text command: {"action": "move"|"rotate", "params": {...}}
  kTwist,        // continuous body twist [v (m/s, forward), omega (rad/s, CCW)] per control step
  // Arms, per control step; the last value is the gripper command s in [0, 1] (1 = fully open):
  kJointPosition,  // [q_1 .. q_n] joint-position targets (rad), then s
  kJointDelta,     // seed 000's q̇ = [Δq_1 .. Δq_n, s]: targets relative to the measured joints
  kEndEffectorDelta,  // [Δx, Δy, Δz (m), Δrx, Δry, Δrz (rad, rotation vector), s], world frame,
                      // relative to the measured grasp-point pose; the world solves the IK
  // Legged loco-manipulation (seed 004), per control step: [forward, lateral, yaw] flags in
  // {-1, 0, 1}, a stance height (m), then the upper body's joint targets (rad) and grippers;
  // the world's low-level controller (EnvOptions::controller) turns the flags into leg motion.
  kLocoCommand,
};

// "json", "twist", "joint_position", "joint_delta", "ee_delta".
std::string to_string(ActionInterface interface);
// Inverse of to_string; throws vla::Error (invalid argument) listing the known names.
ActionInterface parse_action_interface(const std::string& name);

// One sound of an episode's sound track (worlds with a microphone, Features::audio): the kind by
// the audio module's name ("bell", "piano", …; audio::to_string), when it starts (seconds after
// reset), the seed of its waveform and its gain (the waveform peaks at 1.0 before it).
struct SoundCue {
  std::string kind;
  double start_s = 0.0;
  std::uint64_t seed = 0;
  double gain = 0.5;
};

// What to do in an episode.
struct TaskSpec {
  std::string target;       // world-specific goal name, e.g. "ball", "medkit", "trash_bin"
  std::string instruction;  // natural-language instruction; empty → the world samples one
  ActionInterface action_interface = ActionInterface::kJsonCommand;
  bool held_out_instructions = false;  // sample from the held-out paraphrase split
  int max_steps = 0;                   // 0 → the world's default for the interface
  // Worlds with a microphone: this sound track instead of the one the world draws from the
  // seed (benchmark suites that need particular sounds: the tabletop "bell" suite's
  // adversarial classes). nullopt = the seed's own; an empty list = silence (room noise only).
  std::optional<std::vector<SoundCue>> sounds;
};

// One action. Exactly one field is used, according to the task's action interface.
struct Action {
  std::string text;            // kJsonCommand: the JSON command text
  std::vector<double> values;  // kTwist: [v m/s, omega rad/s]; arm interfaces: see above

  static Action command(std::string json) { return Action{std::move(json), {}}; }
  static Action twist(double v, double omega) { return Action{{}, {v, omega}}; }
  static Action vector(std::vector<double> values) { return Action{{}, std::move(values)}; }
};

struct StepResult {
  Observation observation;
  double reward = 0.0;
  bool done = false;       // success, failure, or the step budget is spent (truncated)
  bool success = false;    // the world's own success test holds after this step
  bool failed = false;     // the episode can no longer succeed (tabletop: moved before the bell)
  bool truncated = false;  // the step budget ran out without success or failure
  bool collision = false;  // the robot touched something during the step
  bool rejected = false;   // the action was not executed (malformed, out of range, episode over)
  bool clamped = false;    // the action was executed within the world's limits, not as given
  std::string reason;      // why it was rejected
  int control_steps = 0;   // control periods the step took (a text command takes several)
  double time_s = 0.0;     // simulated seconds since reset, after the step
  // World-specific progress (nav: distance to the goal; tabletop: steps done) is not here:
  // World::describe_step reads it from the env.
};

class Env {
 public:
  virtual ~Env() = default;

  // Starts a new episode; every random choice derives from `seed`.
  virtual Observation reset(std::uint64_t seed, const TaskSpec& task) = 0;
  // Advances the episode. A malformed or out-of-range action is not executed: the result has
  // rejected = true and a reason, and the state does not change.
  virtual StepResult step(const Action& action) = 0;
  // The current observation without stepping; renders the cameras when the env renders.
  virtual Observation observe() = 0;
  // One camera at any size, whether or not the env renders its observations.
  virtual Image render_camera(const std::string& camera, int width, int height) = 0;

  virtual const TaskSpec& task() const = 0;
  virtual int steps() const = 0;     // steps since reset
  virtual bool success() const = 0;  // the world's own success test holds now
  virtual double physics_hz() const = 0;
  virtual double control_hz() const = 0;
  // Plays a sound of `kind` (an audio::SoundKind name) at `gain` into the env's microphone,
  // starting now (`vla serve`'s "play a sound"). Throws vla::Error: kUnsupported when the env
  // (or this episode) has no microphone, saying so; kInvalidArgument for an unknown kind (listing
  // the known ones) or a gain outside (0, 1]. Default: no microphone.
  virtual void inject_sound(const std::string& kind, double gain);
};

}  // namespace vla::sim
