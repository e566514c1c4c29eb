// `vla train`: runs a training recipe (configs/*.yaml; docs/training.md) and writes the run
// directory: checkpoints (atomic, `latest` pointer), metrics.jsonl, loss/lr plots. Data-parallel
// (docs/distributed.md): under torchrun's environment variables this process is one rank;
// `--nproc N` spawns N local ranks of this binary (launch_ranks.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "launch_ranks.h"
#include "train_rl.h"
#include "vla/core/config.h"
#include "vla/core/error.h"
#include "vla/train/distributed_env.h"
#include "vla/train/family_lora_run.h"
#include "vla/train/process_group.h"
#include "vla/train/rl/rl_recipe.h"
#include "vla/train/train_config.h"
#include "vla/train/trainer.h"

namespace vla::app {
namespace {

struct TrainArgs {
  std::string config;
  std::string task, recipe;  // --task WORLD --recipe NAME: configs/WORLD_NAME.yaml
  std::vector<std::string> overrides;
  std::string out;
  bool resume = false;
  bool quiet = false;
  bool print_config = false;
  int nproc = 0;
  double dist_timeout = 30;
  double bucket_mb = 25;
};

// The command line each rank of `--nproc` runs: this one, with the run directory made explicit.
std::vector<std::string> rank_args(const TrainArgs& a, const std::filesystem::path& out) {
  std::vector<std::string> args{"train", "--config", a.config, "--out", out.string()};
  for (const auto& s : a.overrides) args.insert(args.end(), {"--set", s});
  if (a.resume) args.push_back("--resume");
  if (a.quiet) args.push_back("--quiet");
  args.insert(args.end(), {"--dist-timeout", std::to_string(a.dist_timeout), "--dist-bucket-mb",
                           std::to_string(a.bucket_mb)});
  return args;
}

void print_summary(const train::TrainSummary& s) {
  for (const auto& st : s.stages) {
    std::cout << "stage " << st.name << ": " << st.steps << " steps, " << st.parameters.to_string()
              << "\n";
  }
  std::cout << "step " << s.steps;
  if (std::isfinite(s.first_loss)) std::cout << ", loss " << s.first_loss << " -> " << s.last_loss;
  if (std::isfinite(s.last_val_loss)) std::cout << ", val_loss " << s.last_val_loss;
  std::cout << "\ncheckpoint: " << s.checkpoint.string() << "\n";
}

// `init` names a Qwen2-VL / SmolVLA checkpoint: LoRA on its frozen base (family_lora_run.h).
void run_family_train(const TrainArgs& a, const train::TrainConfig& config,
                      const std::filesystem::path& out, bool distributed) {
  if (a.nproc > 0 || distributed)
    throw_bad_config("--nproc / WORLD_SIZE: a family LoRA run (init " + config.init +
                     ") trains in one process");
  train::FamilyRunOptions options;
  options.resume = a.resume;
  options.progress = !a.quiet;
  const train::FamilyRunSummary s = train::run_family_lora(config, out, options);
  std::cout << "family " << s.family << ": LoRA, " << s.parameters.to_string() << "\n"
            << "step " << s.steps << ", loss " << s.first_loss << " -> " << s.last_loss << "\n"
            << "adapter: " << s.adapter_dir.string() << "\n";
}

// --task/--recipe name a recipe under configs/; --config names one directly.
std::string recipe_path(const TrainArgs& a) {
  if (!a.config.empty()) {
    if (!a.task.empty() || !a.recipe.empty()) {
      throw_bad_config("give either --config or --task with --recipe, not both");
    }
    return a.config;
  }
  if (a.task.empty() || a.recipe.empty()) {
    throw_bad_config("vla train needs --config FILE, or --task WORLD --recipe NAME");
  }
  const std::filesystem::path path =
      std::filesystem::path("configs") / (a.task + "_" + a.recipe + ".yaml");
  if (!std::filesystem::exists(path)) {
    std::string known;
    if (std::filesystem::is_directory("configs")) {
      for (const auto& e : std::filesystem::directory_iterator("configs")) {
        const std::string name = e.path().stem().string();
        if (e.path().extension() == ".yaml" && name.rfind(a.task + "_", 0) == 0) {
          known += (known.empty() ? "" : ", ") + name.substr(a.task.size() + 1);
        }
      }
    }
    throw_bad_config("no recipe " + path.string() + " (run from the repository root; " + a.task +
                     " recipes here: " + (known.empty() ? "none" : known) + ")");
  }
  return path.string();
}

void run_train(TrainArgs a) {
  a.config = recipe_path(a);
  if (train::rl::is_rl_recipe(a.config)) {
    if (a.print_config) {  // the recipe with its `base:` chain and --set applied, checked
      train::rl::load_rl_recipe(a.config, a.overrides);
      YAML::Node root = config::load_yaml_with_base(a.config);
      for (const auto& assignment : a.overrides) config::apply_override(root, assignment);
      std::cout << root << "\n";
      return;
    }
    if (a.nproc > 0) throw_bad_config("--nproc: RL recipes train in one process");
    run_rl_train({a.config, a.overrides, a.out, a.resume, a.quiet});
    return;
  }
  // The launch is checked before the recipe: a bad variable is the first thing to fix.
  if (a.nproc > 0 && std::getenv("WORLD_SIZE") != nullptr && !a.print_config) {
    throw_bad_config(
        "--nproc: WORLD_SIZE is already set (this process is a rank of another launcher, "
        "e.g. torchrun); drop --nproc or unset WORLD_SIZE");
  }
  train::DistributedEnv env;
  if (a.nproc == 0 && !a.print_config) env = train::read_distributed_env();
  train::TrainConfig config = train::load_train_config(a.config, a.overrides);
  if (a.print_config) {
    std::cout << config::dump(config);
    return;
  }
  std::filesystem::path out = a.out;
  if (out.empty()) out = config.out;
  if (out.empty()) out = std::filesystem::path("runs") / std::filesystem::path(a.config).stem();
  if (train::is_family_init(config)) {
    run_family_train(a, config, out, env.distributed());
    return;
  }
  if (a.nproc > 0) {  // the ranks load the recipe again, each in its own process
    launch_ranks(a.nproc, rank_args(a, out));
    return;
  }
  env.timeout = std::chrono::milliseconds(static_cast<std::int64_t>(a.dist_timeout * 1000));
  train::TrainOptions options;
  options.resume = a.resume;
  options.progress = !a.quiet && env.rank == 0;
  options.bucket_bytes = static_cast<std::size_t>(a.bucket_mb * 1024 * 1024);
  if (env.distributed()) options.group = train::ProcessGroup::join(env);
  train::Trainer trainer(config, out, options);
  const train::TrainSummary s = trainer.run();
  if (env.rank == 0) print_summary(s);
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto o = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", "Train a policy from a YAML recipe (stages, LoRA)");
  cmd->add_option("--config", o->config, "training recipe, e.g. configs/nav_flow.yaml")
      ->check(CLI::ExistingFile);
  cmd->add_option("--task", o->task,
                  "with --recipe: the world whose recipe configs/TASK_RECIPE.yaml to run");
  cmd->add_option("--recipe", o->recipe,
                  "with --task: the recipe's name, e.g. --task loco --recipe lmo (the low-level "
                  "controller, by reinforcement learning; docs/rl.md)");
  cmd->add_option("--set", o->overrides, "override a config key: --set optim.lr=1e-3 (repeatable)");
  cmd->add_option("--out", o->out, "run directory (default: the config's `out`, else runs/<name>)");
  cmd->add_flag("--resume", o->resume, "continue from OUT/checkpoints/latest");
  cmd->add_flag("--quiet", o->quiet, "no progress bar");
  cmd->add_flag("--print-config", o->print_config,
                "print the effective recipe (its `base:` chain and --set applied) and exit");
  cmd->add_option("--nproc", o->nproc,
                  "data-parallel: spawn N local ranks of this command (docs/distributed.md); "
                  "each trains batch_size examples of every global batch")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--dist-timeout", o->dist_timeout,
                  "data-parallel: seconds a collective waits for the other ranks before failing")
      ->check(CLI::Range(1.0, 86400.0))
      ->capture_default_str();
  cmd->add_option("--dist-bucket-mb", o->bucket_mb,
                  "data-parallel: MB of gradients per all-reduce bucket (launched during backward)")
      ->check(CLI::Range(0.001, 4096.0))
      ->capture_default_str();
  cmd->callback([o] { run_train(*o); });
}

}  // namespace vla::app
