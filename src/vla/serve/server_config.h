// ServerConfig: the knobs of `vla serve`'s HTTP/WebSocket server, one plain struct with visit()
// and validate(). The defaults are safe: loopback only, bounded bodies, messages, connections
// and queues, and timeouts on every read.
#pragma once

#include <cstddef>
#include <string>

namespace vla::serve {

struct ServerConfig {
  std::string host = "127.0.0.1";  // bind address; non-loopback needs a token
  int port = 8000;                 // 0 = any free port (tests)
  std::string token;               // "" = no token (loopback only)
  int io_threads = 2;              // Asio threads: parsing, routing, WebSocket I/O
  int worker_threads = 2;          // inference and other blocking handlers
  int max_queued_jobs = 32;        // blocking jobs waiting for a worker; more → 503
  // Open TCP connections. When full, a new one sheds the oldest connection still without a
  // complete request head (then the oldest idle keep-alive one); 503 only when none is.
  int max_connections = 64;
  std::size_t max_body_bytes = 8u << 20;         // HTTP request body; more → 413
  std::size_t max_header_bytes = 16u << 10;      // HTTP request head; more → 431
  std::size_t max_ws_message_bytes = 16u << 20;  // WebSocket message; more → close 1009
  double header_timeout_s = 5.0;    // whole request head: from accept, or from its first byte
  double read_timeout_s = 10.0;     // request body, and writing a response
  double idle_timeout_s = 30.0;     // keep-alive connection waiting for its next request
  double shutdown_timeout_s = 2.0;  // on stop, for WebSockets to finish their close handshake
  double ws_idle_timeout_s = 60.0;  // WebSocket with no traffic (pings keep live peers open)
  double camera_fps = 15.0;         // frames pushed per camera WebSocket at most

  template <class V>
  void visit(V& v) {
    v("host", host);
    v("port", port);
    v("token", token);
    v("io_threads", io_threads);
    v("worker_threads", worker_threads);
    v("max_queued_jobs", max_queued_jobs);
    v("max_connections", max_connections);
    v("max_body_bytes", max_body_bytes);
    v("max_header_bytes", max_header_bytes);
    v("max_ws_message_bytes", max_ws_message_bytes);
    v("header_timeout_s", header_timeout_s);
    v("read_timeout_s", read_timeout_s);
    v("idle_timeout_s", idle_timeout_s);
    v("shutdown_timeout_s", shutdown_timeout_s);
    v("ws_idle_timeout_s", ws_idle_timeout_s);
    v("camera_fps", camera_fps);
  }

  // Throws vla::Error (bad config) naming the field; refuses a non-loopback host (0.0.0.0, a
  // LAN address) without a token.
  void validate() const;
  bool loopback() const;
};

}  // namespace vla::serve
