// RlTask: a batch of simulated environments a reinforcement-learning trainer (train/rl/) steps
// together — flat float observations in, bounded continuous actions out, a shaped reward and
// episode ends. Worlds offer them by name (World::rl_tasks, World::make_rl_task): the loco
// world's low-level locomotion controller (seed 004's LMO) and its velocity-tracking baseline.
//
// Unlike Env (one episode, images, instructions, the world's action interfaces), an RlTask is
// made for throughput: no rendering, many environments, and the implementation may step them on
// several threads inside step(). It is torch-free, as all of sim is; the trainer turns the
// buffers into tensors. Not thread-safe: one caller.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace vla::sim {

struct RlSpec {
  int observation_dim = 0;
  int action_dim = 0;
  std::vector<std::string> observation_names;  // observation_dim entries
  std::vector<std::string> action_names;       // action_dim entries
  double control_hz = 50.0;                    // one step() is one control period
  int max_episode_steps = 0;                   // an episode is truncated after this many steps
  int phases = 1;                              // curriculum phases set_phase accepts (1..phases)
};

// What one step() of every environment produced, row-major by environment.
struct RlStepResult {
  // The next observation of each environment; for an environment whose episode ended in this
  // step it is the first observation of its next episode (environments reset themselves).
  std::vector<float> observations;       // num_envs × observation_dim
  std::vector<float> rewards;            // num_envs
  std::vector<std::uint8_t> terminated;  // the episode ended for good (a fall): no bootstrap
  std::vector<std::uint8_t> truncated;   // the step budget ran out: bootstrap from final_obs
  // The last observation of the episode that ended, for the environments with truncated = 1
  // (others: unspecified), so the trainer can bootstrap the value of the state it cut off.
  std::vector<float> final_observations;  // num_envs × observation_dim
  // Means over the environments of named per-step terms (reward components, tracking errors),
  // for logs and curves.
  std::map<std::string, double> terms;
};

struct RlOptions {
  int num_envs = 64;
  int threads = 1;  // environments are stepped on this many threads inside step()
  // Task-specific settings by name over the task's defaults; make_rl_task refuses a name the
  // task does not know, listing the ones it does.
  std::map<std::string, double> settings;
};

class RlTask {
 public:
  virtual ~RlTask() = default;

  virtual const RlSpec& spec() const = 0;
  virtual int num_envs() const = 0;
  // Starts every environment's first episode; every random choice derives from `seed`.
  // Returns the observations (num_envs × observation_dim).
  virtual std::vector<float> reset(std::uint64_t seed) = 0;
  // `actions`: num_envs × action_dim values, each meant in [-1, 1] (larger ones are clamped).
  // Throws vla::Error (invalid argument) on a wrong size or a non-finite value.
  virtual void step(const std::vector<float>& actions, RlStepResult& result) = 0;
  // Curriculum phase, 1-based (seed 004: 1 basic gait, 2 precision and stability). Takes effect
  // at each environment's next episode. Throws vla::Error (invalid argument) outside 1..phases.
  virtual void set_phase(int phase) = 0;
  // Task-level measures accumulated since reset(), for judging a trained policy (loco's test
  // protocol: stopping error, terminal yaw drift, falls per hour); empty where a task has none.
  virtual std::map<std::string, double> metrics() const { return {}; }
};

}  // namespace vla::sim
