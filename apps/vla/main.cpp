// vla: one binary for simulate → record → train → evaluate → serve.
//
// Exit codes: 0 success, 1 a vla::Error or other failure while running (message on stderr),
// 2 a usage error (unknown flag, bad value) — the same convention as most Unix tools.
#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <string>

#include "commands.h"
#include "vla/core/error.h"
#include "vla/core/log.h"

namespace {

// The first word on the command line that is neither a top-level option nor its value, when it
// names no subcommand. CLI11 handles `--help` before it looks at the words, so `vla view --help`
// would print the top-level help and exit 0; an unknown subcommand is a usage error either way.
std::optional<std::string> unknown_subcommand(CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") return std::nullopt;
    if (word.size() > 1 && word[0] == '-') {
      // A top-level option given as "--name value" consumes the next word.
      const auto* option = app.get_option_no_throw(word.substr(0, word.find('=')));
      if (option != nullptr && word.find('=') == std::string::npos &&
          option->get_items_expected_min() > 0) {
        ++i;
      }
      continue;
    }
    for (const auto* sub : app.get_subcommands({})) {
      if (sub->check_name(word)) return std::nullopt;
    }
    return word;
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"libvla: Vision-Language-Action robot policies in one native binary", "vla"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("vla ") + VLA_VERSION);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.parse_complete_callback([&] { vla::log::set_level(log_level); });
  vla::app::add_all_commands(app);
  if (const auto unknown = unknown_subcommand(app, argc, argv)) {
    std::cerr << "vla: unknown subcommand '" << *unknown << "' (see 'vla --help')\n";
    return 2;
  }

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
