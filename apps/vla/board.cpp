// `vla board RUNS_DIR`: the training dashboard — loss, validation loss, learning rate and
// throughput of every run under RUNS_DIR against step, live while training (docs/board.md).
// Thin: parse flags, start serve::BoardServer, wait for a signal (page_command.h).
#include <memory>
#include <string>

#include "commands.h"
#include "page_command.h"
#include "vla/serve/board_api.h"

namespace vla::app {

void add_board_command(CLI::App& app) {
  auto o = std::make_shared<PageOptions>();
  CLI::App* cmd = add_page_subcommand(
      app, "board", "Training dashboard: loss, validation loss, lr and throughput of runs, live",
      "RUNS_DIR", "a run folder (with metrics.jsonl) or a folder of runs (e.g. runs/)", *o);
  cmd->callback([o] {
    serve_page_until_signal<serve::BoardServer>(
        "board", *o, [&](const serve::BoardServer&) { return "the runs under " + o->dir; });
  });
}

}  // namespace vla::app
