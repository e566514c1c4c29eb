// `vla view DATASET_DIR`: the dataset viewer — episodes with their cameras, depth, state and
// action plots, sound and annotations; frame sets and QA sets with their labels (docs/view.md).
// Thin: parse flags, start serve::ViewServer, wait for a signal.
#include <iostream>
#include <string>

#include "commands.h"
#include "signal_wait.h"
#include "vla/core/log.h"
#include "vla/serve/view_api.h"

namespace vla::app {

void add_view_command(CLI::App& app) {
  struct Options {
    std::string dataset_dir;
    std::string host = "127.0.0.1";
    int port = 8080;
    std::string token;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "view", "Dataset viewer: episodes (cameras, depth, plots, sound), frame sets, QA sets");
  cmd->add_option("DATASET_DIR", o->dataset_dir,
                  "a folder with episodes.hdf5, labels.csv + images/ or qa.csv + images/")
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
    serve::ViewServer server(config, o->dataset_dir);  // refuses a folder that holds no dataset
    server.start();
    std::string kinds;
    for (const auto& k : server.api().kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
    std::cout << "vla view: " << server.url(/*with_token=*/true) << std::endl;
    std::cout << "vla view: showing " << o->dataset_dir << " (" << kinds << "); Ctrl-C stops"
              << std::endl;
    const int signal = stop_signals.wait();
    log::info("view: {} received, stopping", StopSignals::name(signal));
    server.stop();
    std::cout << "vla view: stopped" << std::endl;
  });
}

}  // namespace vla::app
