// Levelled, structured logging for the whole project, on top of spdlog (chosen: the de-facto C++
// logging library, packaged by Debian, fmt-style formatting, thread-safe sinks).
//
//   vla::log::info("recorded {} episodes to {}", n, path);
//
// Messages go to stderr so that stdout stays clean for a command's real output (tables, JSON).
#pragma once

#include <spdlog/spdlog.h>

#include <string_view>

namespace vla::log {

// "trace" | "debug" | "info" | "warn" | "error" | "off"; anything else throws vla::Error.
void set_level(std::string_view level);

template <typename... Args>
void debug(spdlog::format_string_t<Args...> fmt, Args&&... args) {
  spdlog::debug(fmt, std::forward<Args>(args)...);
}
template <typename... Args>
void info(spdlog::format_string_t<Args...> fmt, Args&&... args) {
  spdlog::info(fmt, std::forward<Args>(args)...);
}
template <typename... Args>
void warn(spdlog::format_string_t<Args...> fmt, Args&&... args) {
  spdlog::warn(fmt, std::forward<Args>(args)...);
}
template <typename... Args>
void error(spdlog::format_string_t<Args...> fmt, Args&&... args) {
  spdlog::error(fmt, std::forward<Args>(args)...);
}

}  // namespace vla::log
