#include "train_rl.h"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "vla/core/file_io.h"
#include "vla/sim/registry.h"
#include "vla/sim/rl_task.h"
#include "vla/train/rl/actor_eval.h"
#include "vla/train/rl/ppo_trainer.h"
#include "vla/train/rl/rl_recipe.h"

namespace vla::app {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_interrupt(int) {
  g_stop = true;
}

// The task's test protocol (settings protocol = 1, disturb as given) run by the trained actor.
nlohmann::json protocol_report(const sim::World& world, const train::rl::RlRecipe& recipe,
                               const std::filesystem::path& actor, bool disturb) {
  sim::RlOptions options;
  options.num_envs = recipe.rl.eval_episodes;  // one protocol episode each
  options.threads = recipe.rl.env_threads;
  options.settings = recipe.rl.settings;
  options.settings["protocol"] = 1;
  options.settings["disturb"] = disturb ? 1 : 0;
  auto task = world.make_rl_task(recipe.rl.task, options);
  const auto eval =
      train::rl::evaluate_actor(*task, actor, recipe.rl.eval_episodes, recipe.ppo.seed + 991);
  nlohmann::json j = task->metrics();
  j["mean_return"] = eval.mean_return;
  j["episodes"] = eval.episodes;
  j["episodes_ended_by_a_fall"] = eval.terminated;
  return j;
}

}  // namespace

void run_rl_train(const RlTrainArgs& a) {
  const train::rl::RlRecipe recipe = train::rl::load_rl_recipe(a.recipe, a.overrides);
  const sim::World& world = sim::find_world(recipe.rl.world);
  sim::RlOptions options;
  options.num_envs = recipe.rl.num_envs;
  options.threads = recipe.rl.env_threads;
  options.settings = recipe.rl.settings;
  auto task = world.make_rl_task(recipe.rl.task, options);
  std::filesystem::path out = a.out;
  if (out.empty()) out = recipe.out;
  if (out.empty()) out = std::filesystem::path("runs") / a.recipe.stem();
  train::rl::PpoConfig ppo = recipe.ppo;
  ppo.progress = ppo.progress && !a.quiet;
  train::rl::PpoRunOptions run;
  run.resume = a.resume;
  // Ctrl-C ends the run with a checkpoint (resume with --resume).
  auto* previous = std::signal(SIGINT, on_interrupt);
  run.stop_requested = [] { return g_stop.load(); };
  const auto result = train::rl::train_ppo(*task, ppo, out.string(), run);
  std::signal(SIGINT, previous);
  std::cout << world.name() << "/" << recipe.rl.task << ": " << result.iterations << " iterations, "
            << result.steps << " environment steps, mean episode return "
            << result.mean_episode_return << ", " << result.wall_s
            << " s\nactor: " << result.actor.string() << "\n";
  if (result.stopped || recipe.rl.eval_episodes == 0) return;
  nlohmann::json report;
  for (const bool disturb : {false, true}) {
    const char* key = disturb ? "with_arm_motion" : "arms_at_rest";
    report[key] = protocol_report(world, recipe, result.actor, disturb);
    const auto& m = report[key];
    if (m.contains("stop_error_m")) {
      std::printf(
          "protocol, %s: walked %.0f%% of cruise, stopping error %.3f m, yaw drift %.2f deg, "
          "falls %d (%.1f per hour), return %.1f\n",
          key, 100.0 * m["walk_ratio"].get<double>(), m["stop_error_m"].get<double>(),
          m["yaw_drift_deg"].get<double>(), static_cast<int>(m["falls"].get<double>()),
          m["falls_per_hour"].get<double>(), m["mean_return"].get<double>());
    }
  }
  write_file_atomic(out / "protocol.json", report.dump(2) + "\n");
  std::cout << "protocol: " << (out / "protocol.json").string() << "\n";
}

}  // namespace vla::app
