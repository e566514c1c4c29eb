#include "vla/serve/server_config.h"

#include "vla/core/error.h"
#include "vla/serve/access.h"

namespace vla::serve {

bool ServerConfig::loopback() const {
  return is_loopback_host(host);
}

void ServerConfig::validate() const {
  const auto bad = [](const std::string& field, const std::string& rule) {
    throw_bad_config("server." + field + " " + rule);
  };
  if (host.empty()) bad("host", "must not be empty (127.0.0.1 serves this machine only)");
  if (!loopback() && token.empty()) {
    bad("host", "is '" + host +
                    "', which other machines can reach: set a token (--token) so that only "
                    "you can drive the robot, or bind 127.0.0.1");
  }
  if (port < 0 || port > 65535) bad("port", "must be in 0..65535");
  if (io_threads < 1 || io_threads > 64) bad("io_threads", "must be in 1..64");
  if (worker_threads < 1 || worker_threads > 64) bad("worker_threads", "must be in 1..64");
  if (max_queued_jobs < 1) bad("max_queued_jobs", "must be at least 1");
  if (max_connections < 1) bad("max_connections", "must be at least 1");
  if (max_body_bytes < 1024) bad("max_body_bytes", "must be at least 1024");
  if (max_header_bytes < 1024) bad("max_header_bytes", "must be at least 1024");
  if (max_ws_message_bytes < 1024) bad("max_ws_message_bytes", "must be at least 1024");
  if (!(header_timeout_s > 0)) bad("header_timeout_s", "must be positive");
  if (!(read_timeout_s > 0)) bad("read_timeout_s", "must be positive");
  if (!(shutdown_timeout_s >= 0)) bad("shutdown_timeout_s", "must not be negative");
  if (!(idle_timeout_s > 0)) bad("idle_timeout_s", "must be positive");
  if (!(ws_idle_timeout_s > 0)) bad("ws_idle_timeout_s", "must be positive");
  if (!(camera_fps > 0 && camera_fps <= 60)) bad("camera_fps", "must be in (0, 60]");
  if (token.find_first_of(" \t\r\n") != std::string::npos) {
    bad("token", "must not contain white space");
  }
}

}  // namespace vla::serve
