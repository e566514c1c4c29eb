#include "vla/core/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <mutex>
#include <string>

#include "vla/core/error.h"

namespace vla::log {
namespace {

// The default logger writes to stderr with a compact pattern: time, level, message.
void install_stderr_logger() {
  static std::once_flag once;
  std::call_once(once, [] {
    auto logger = spdlog::stderr_color_mt("vla");
    logger->set_pattern("%H:%M:%S.%e %^%l%$ %v");
    spdlog::set_default_logger(logger);
  });
}

}  // namespace

void set_level(std::string_view level) {
  install_stderr_logger();
  const auto parsed = spdlog::level::from_str(std::string(level));
  // from_str maps unknown names to "off"; only accept "off" when it was asked for.
  if (parsed == spdlog::level::off && level != "off") {
    throw_invalid_argument("unknown log level '" + std::string(level) +
                           "' (expected trace, debug, info, warn, error or off)");
  }
  spdlog::set_level(parsed);
}

}  // namespace vla::log
