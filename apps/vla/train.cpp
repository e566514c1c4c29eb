// `vla train`: runs a training recipe (configs/*.yaml; docs/training.md) and writes the run
// directory: checkpoints (atomic, `latest` pointer), metrics.jsonl, loss/lr plots.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "vla/core/config.h"
#include "vla/train/train_config.h"
#include "vla/train/trainer.h"

namespace vla::app {

void add_train_command(CLI::App& app) {
  struct Options {
    std::string config;
    std::vector<std::string> overrides;
    std::string out;
    bool resume = false;
    bool quiet = false;
    bool print_config = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("train", "Train a policy from a YAML recipe (stages, LoRA)");
  cmd->add_option("--config", o->config, "training recipe, e.g. configs/nav_flow.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->overrides, "override a config key: --set optim.lr=1e-3 (repeatable)");
  cmd->add_option("--out", o->out, "run directory (default: the config's `out`, else runs/<name>)");
  cmd->add_flag("--resume", o->resume, "continue from OUT/checkpoints/latest");
  cmd->add_flag("--quiet", o->quiet, "no progress bar");
  cmd->add_flag("--print-config", o->print_config,
                "print the effective recipe (its `base:` chain and --set applied) and exit");
  cmd->callback([o] {
    train::TrainConfig config = train::load_train_config(o->config, o->overrides);
    if (o->print_config) {
      std::cout << config::dump(config);
      return;
    }
    std::filesystem::path out = o->out;
    if (out.empty()) out = config.out;
    if (out.empty()) out = std::filesystem::path("runs") / std::filesystem::path(o->config).stem();
    train::TrainOptions options;
    options.resume = o->resume;
    options.progress = !o->quiet;
    train::Trainer trainer(config, out, options);
    const train::TrainSummary s = trainer.run();
    for (const auto& st : s.stages) {
      std::cout << "stage " << st.name << ": " << st.steps << " steps, "
                << st.parameters.to_string() << "\n";
    }
    std::cout << "step " << s.steps;
    if (std::isfinite(s.first_loss))
      std::cout << ", loss " << s.first_loss << " -> " << s.last_loss;
    if (std::isfinite(s.last_val_loss)) std::cout << ", val_loss " << s.last_val_loss;
    std::cout << "\ncheckpoint: " << s.checkpoint.string() << "\n";
  });
}

}  // namespace vla::app
