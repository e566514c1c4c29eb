#include "vla/serve/server.h"

#include "vla/core/error.h"
#include "vla/serve/api.h"
#include "vla/serve/camera_stream.h"
#include "vla/serve/http_server.h"
#include "vla/serve/policy_endpoint.h"
#include "vla/serve/server_url.h"

namespace vla::serve {

Server::Server(ServerConfig config, std::shared_ptr<runtime::ActionSource> source,
               std::shared_ptr<runtime::Session> session)
    : source_(std::move(source)), session_(std::move(session)) {
  if (!source_) throw_invalid_argument("serve::Server needs an action source");
  config.validate();
  metrics_.set_help("vla_http_requests_total", "HTTP requests answered, by route and status");
  metrics_.set_help("vla_http_request_seconds", "HTTP request handling time, by route");
  metrics_.set_help("vla_http_rejected_total", "Requests refused before routing, by reason");
  metrics_.set_help("vla_http_shed_total",
                    "Connections closed to admit a new one when full, by what they were doing");
  metrics_.set_help("vla_act_infer_seconds", "Policy inference time of POST /v1/act");
  metrics_.set_help("vla_policy_ws_seconds", "Policy WebSocket request time (decode + infer)");
  metrics_.set_help("vla_policy_ws_messages_total", "Policy WebSocket requests, by result");
  api_ = std::make_unique<Api>(source_, session_, metrics_);
  WebSocketRoutes ws;
  auto policy = std::make_shared<PolicyEndpoint>(source_, metrics_);
  ws.message["/"] = policy;  // openpi clients connect to ws://host:port
  ws.message["/v1/policy"] = policy;
  // ?name=NAME picks a camera; without it the policy's, as the one-camera page asks.
  if (session_) ws.streams["/v1/camera"] = api_->camera_streams();
  http_ =
      std::make_unique<HttpServer>(std::move(config), api_->make_router(), std::move(ws), metrics_);
}

Server::~Server() {
  stop();
}

void Server::start() {
  http_->start();
}
void Server::stop() {
  if (http_) http_->stop();
}
int Server::port() const {
  return http_->port();
}

std::string Server::url(bool with_token) const {
  return server_url(http_->config(), port(), with_token);
}

}  // namespace vla::serve
