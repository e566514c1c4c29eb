// vla: one binary for simulate → record → train → evaluate → serve.
//
// Exit codes: 0 success, 1 a vla::Error or other failure while running (message on stderr),
// 2 a usage error (unknown flag, bad value) — the same convention as most Unix tools.
#include <cstdio>
#include <exception>
#include <iostream>

#include "commands.h"
#include "vla/core/error.h"
#include "vla/core/log.h"

int main(int argc, char** argv) {
  CLI::App app{"libvla: Vision-Language-Action robot policies in one native binary", "vla"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("vla ") + VLA_VERSION);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.parse_complete_callback([&] { vla::log::set_level(log_level); });
  vla::app::add_all_commands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "vla: " << e.what() << " (see 'vla --help')\n";
    return 2;
  } catch (const vla::Error& e) {
    std::cerr << "vla: " << vla::to_string(e.category()) << ": " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "vla: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
