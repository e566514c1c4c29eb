// `vla board RUNS_DIR`: the training dashboard — loss, validation loss, learning rate and
// throughput of every run under RUNS_DIR against step, live while training (docs/board.md).
// Thin: parse flags, start serve::BoardServer, wait for a signal.
#include <iostream>
#include <string>

#include "commands.h"
#include "signal_wait.h"
#include "vla/core/log.h"
#include "vla/serve/board_api.h"

namespace vla::app {

void add_board_command(CLI::App& app) {
  struct Options {
    std::string runs_dir;
    std::string host = "127.0.0.1";
    int port = 8080;
    std::string token;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "board", "Training dashboard: loss, validation loss, lr and throughput of runs, live");
  cmd->add_option("RUNS_DIR", o->runs_dir,
                  "a run folder (with metrics.jsonl) or a folder of runs (e.g. runs/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--host", o->host, "bind address (non-loopback needs --token)")
      ->capture_default_str();
  cmd->add_option("--port", o->port, "TCP port (0 = any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->add_option("--token", o->token,
                  "token required on /v1/ endpoints (Authorization: Bearer T)");
  cmd->callback([o] {
    StopSignals stop_signals;  // before any thread starts
    serve::ServerConfig config;
    config.host = o->host;
    config.port = o->port;
    config.token = o->token;
    config.validate();
    serve::BoardServer server(config, o->runs_dir);
    server.start();
    std::cout << "vla board: " << server.url(/*with_token=*/true) << std::endl;
    std::cout << "vla board: showing the runs under " << o->runs_dir << "; Ctrl-C stops"
              << std::endl;
    const int signal = stop_signals.wait();
    log::info("board: {} received, stopping", StopSignals::name(signal));
    server.stop();
    std::cout << "vla board: stopped" << std::endl;
  });
}

}  // namespace vla::app
