// HttpServer: the HTTP/1.1 + WebSocket server (Boost.Beast over Asio) behind `vla serve`.
// Beast-free header; the implementation is http_server.cpp (HTTP) and websocket_session.cpp
// (WebSocket), the only two translation units that compile Beast.
//
// Model: `io_threads` Asio threads accept, parse, route and do all socket I/O asynchronously;
// routes marked blocking and WebSocket policy messages run on a WorkQueue of `worker_threads`
// with a bounded queue (full → 503 / an error frame). Hardening, all from ServerConfig:
//   * connections: at most max_connections open; the next one gets 503 and is closed;
//   * requests: header ≤ max_header_bytes (431), body ≤ max_body_bytes (413, answered from the
//     Content-Length before the body is read; the connection is then closed after a short,
//     bounded drain so the client sees the answer), read_timeout_s per request (a request not
//     received in time is dropped), idle_timeout_s between keep-alive requests;
//   * WebSocket: messages ≤ max_ws_message_bytes (close 1009), idle timeout with pings;
//   * access (access.h): Host / Origin checks on every request and upgrade, the token on
//     every route that needs it and on both WebSockets;
//   * errors are JSON {"error": "..."} with no internals (router.h).
// WebSocket URLs: "/" and "/v1/policy" (the openpi policy protocol — openpi clients connect to
// the bare host:port), "/v1/camera" (JPEG frames). A plain GET "/" is the web UI.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "vla/serve/metrics.h"
#include "vla/serve/router.h"
#include "vla/serve/server_config.h"
#include "vla/serve/websocket_endpoint.h"

namespace vla::serve {

struct WebSocketRoutes {
  std::map<std::string, std::shared_ptr<MessageEndpoint>> message;  // path → endpoint
  std::map<std::string, std::shared_ptr<StreamEndpoint>> streams;   // path → push stream
};

class HttpServer {
 public:
  // Validates `config` (vla::Error, bad config).
  HttpServer(ServerConfig config, Router router, WebSocketRoutes websockets, Metrics& metrics);
  ~HttpServer();  // stop()
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds and starts the threads; throws vla::Error (kIo) when the address cannot be bound.
  void start();
  // Idempotent: closes the listener and every connection, joins all threads.
  void stop();
  int port() const;  // the bound port (useful with config.port = 0)
  const ServerConfig& config() const;

  struct Impl;  // opaque; public so that the connection classes in http_server.cpp can name it

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace vla::serve
