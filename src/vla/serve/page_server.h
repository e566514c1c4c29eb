// PageServer<Api>: one web page's API on its own HTTP server — `vla board` (BoardApi) and
// `vla view` (ViewApi) are this shape: an Api built from a folder, whose make_router() answers
// the page, its assets and its /v1/ endpoints, and no WebSockets. RouterServer is the part that
// does not depend on the Api (HttpServer and its request metrics), kept out of the header so
// that Beast is compiled in http_server.cpp only.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "vla/serve/metrics.h"
#include "vla/serve/router.h"
#include "vla/serve/server_config.h"

namespace vla::serve {

class HttpServer;

// HttpServer over `router`, counting requests in its own Metrics.
class RouterServer {
 public:
  RouterServer(ServerConfig config, Router router);  // config must be valid
  ~RouterServer();
  RouterServer(const RouterServer&) = delete;
  RouterServer& operator=(const RouterServer&) = delete;

  void start();  // throws vla::Error (kIo) when the address cannot be bound
  void stop();   // idempotent
  int port() const;
  // "http://127.0.0.1:PORT/" (with "#token=…" when a token is set and asked for; server_url.h).
  std::string url(bool with_token = false) const;

 private:
  Metrics metrics_;
  std::unique_ptr<HttpServer> http_;
};

template <class Api>
class PageServer {
 public:
  // Throws vla::Error for an invalid config (checked before `dir` is read) and whatever Api's
  // constructor throws for `dir`.
  PageServer(ServerConfig config, std::filesystem::path dir)
      : api_(make_api(config, std::move(dir))), http_(std::move(config), api_->make_router()) {}

  const Api& api() const { return *api_; }
  void start() { http_.start(); }
  void stop() { http_.stop(); }
  int port() const { return http_.port(); }
  std::string url(bool with_token = false) const { return http_.url(with_token); }

 private:
  static std::unique_ptr<Api> make_api(const ServerConfig& config, std::filesystem::path dir) {
    config.validate();
    return std::make_unique<Api>(std::move(dir));
  }

  // The router holds `this` of *api_: http_ is declared after it, so it stops and goes first.
  std::unique_ptr<Api> api_;
  RouterServer http_;
};

}  // namespace vla::serve
