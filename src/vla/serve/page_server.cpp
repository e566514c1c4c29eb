#include "vla/serve/page_server.h"

#include "vla/serve/http_server.h"
#include "vla/serve/server_url.h"

namespace vla::serve {

RouterServer::RouterServer(ServerConfig config, Router router) {
  metrics_.set_help("vla_http_requests_total", "HTTP requests answered, by route and status");
  http_ = std::make_unique<HttpServer>(std::move(config), std::move(router), WebSocketRoutes{},
                                       metrics_);
}

RouterServer::~RouterServer() {
  stop();
}

void RouterServer::start() {
  http_->start();
}

void RouterServer::stop() {
  if (http_) http_->stop();
}

int RouterServer::port() const {
  return http_->port();
}

std::string RouterServer::url(bool with_token) const {
  return server_url(http_->config(), port(), with_token);
}

}  // namespace vla::serve
