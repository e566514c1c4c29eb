// Server: everything `vla serve` runs, assembled — the REST API and web UI (api.h), the openpi
// policy WebSocket (policy_endpoint.h), the camera WebSocket (camera_stream.h), metrics, and the
// HTTP server (http_server.h) — over an ActionSource and an optional runtime::Session.
//
//   auto session = runtime::make_sim_session(runtime_config, source);
//   serve::Server server(config, source, session);
//   server.start();                   // binds; server.url() is where the UI is
//   ...                               // until SIGINT
//   server.stop();
#pragma once

#include <memory>
#include <string>

#include "vla/runtime/action_source.h"
#include "vla/runtime/session.h"
#include "vla/serve/metrics.h"
#include "vla/serve/server_config.h"

namespace vla::serve {

class Api;
class HttpServer;

class Server {
 public:
  // `session` may be null: then only /v1/act, /v1/info and the policy WebSocket are served.
  Server(ServerConfig config, std::shared_ptr<runtime::ActionSource> source,
         std::shared_ptr<runtime::Session> session);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  void start();  // throws vla::Error (kIo) when the address cannot be bound
  void stop();   // idempotent
  int port() const;
  // "http://127.0.0.1:8000/" (with "#token=…" for the web UI when a token is set).
  std::string url(bool with_token = false) const;
  Metrics& metrics() { return metrics_; }

 private:
  Metrics metrics_;
  std::shared_ptr<runtime::ActionSource> source_;
  std::shared_ptr<runtime::Session> session_;
  std::unique_ptr<Api> api_;  // its routes live in http_'s router
  std::unique_ptr<HttpServer> http_;
};

}  // namespace vla::serve
