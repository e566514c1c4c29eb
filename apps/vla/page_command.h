// What `vla board` and `vla view` share: both serve one page (serve/page_server.h) from a folder
// until Ctrl-C, with the same --host / --port / --token flags and the same start-up and
// shutdown lines; each command adds only its folder argument and what it says it is showing.
#pragma once

#include <iostream>
#include <string>

#include "commands.h"
#include "signal_wait.h"
#include "vla/core/log.h"
#include "vla/serve/server_config.h"

namespace vla::app {

// What such a command is given: the folder it shows and the server's flags.
struct PageOptions {
  std::string dir;
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string token;

  serve::ServerConfig config() const;  // validated: throws vla::Error when it is not
};

// `vla NAME DIR_NAME [--host] [--port] [--token]` on `app`, writing to `options` (which must
// outlive the parse); DIR_NAME must be an existing folder. The caller sets the callback.
CLI::App* add_page_subcommand(CLI::App& app, const std::string& name,
                              const std::string& description, const std::string& dir_name,
                              const std::string& dir_help, PageOptions& options);

// `vla NAME`'s run: Server(config, dir), started; prints its URL and "showing " + showing(server),
// waits for SIGINT / SIGTERM, stops it. A template because each Server is its own type.
template <class Server, class Showing>
void serve_page_until_signal(const std::string& name, const PageOptions& options, Showing showing) {
  StopSignals stop_signals;  // before any thread starts
  const serve::ServerConfig config = options.config();
  Server server(config, options.dir);
  server.start();
  std::cout << "vla " << name << ": " << server.url(/*with_token=*/true) << std::endl;
  std::cout << "vla " << name << ": showing " << showing(server) << "; Ctrl-C stops" << std::endl;
  const int signal = stop_signals.wait();
  log::info("{}: {} received, stopping", name, StopSignals::name(signal));
  server.stop();
  std::cout << "vla " << name << ": stopped" << std::endl;
}

}  // namespace vla::app
