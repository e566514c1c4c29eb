#include "page_command.h"

namespace vla::app {

serve::ServerConfig PageOptions::config() const {
  serve::ServerConfig config;
  config.host = host;
  config.port = port;
  config.token = token;
  config.validate();
  return config;
}

CLI::App* add_page_subcommand(CLI::App& app, const std::string& name,
                              const std::string& description, const std::string& dir_name,
                              const std::string& dir_help, PageOptions& options) {
  CLI::App* cmd = app.add_subcommand(name, description);
  cmd->add_option(dir_name, options.dir, dir_help)->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--host", options.host, "bind address (non-loopback needs --token)")
      ->capture_default_str();
  cmd->add_option("--port", options.port, "TCP port (0 = any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->add_option("--token", options.token,
                  "token required on /v1/ endpoints (Authorization: Bearer T)");
  return cmd;
}

}  // namespace vla::app
