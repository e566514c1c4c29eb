// Internal to the server: the WebSocket sessions that http_server.cpp hands an upgraded
// connection to. Includes Beast, so only http_server.cpp and websocket_session.cpp include it.
#pragma once

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <memory>

#include "vla/serve/metrics.h"
#include "vla/serve/server_config.h"
#include "vla/serve/websocket_endpoint.h"
#include "vla/serve/work_queue.h"

namespace vla::serve::detail {

// What every session needs from the server; outlives every session (the server joins its
// threads before destroying it).
struct ServerContext {
  const ServerConfig& config;
  WorkQueue& work;
  Metrics& metrics;
};

// Held by a connection for its lifetime; releasing it frees a max_connections slot.
using ConnectionSlot = std::shared_ptr<void>;

using UpgradeRequest = boost::beast::http::request<boost::beast::http::string_body>;

void run_message_websocket(boost::beast::tcp_stream stream, UpgradeRequest upgrade,
                           std::unique_ptr<MessageHandler> handler, const ServerContext& context,
                           ConnectionSlot slot);
void run_stream_websocket(boost::beast::tcp_stream stream, UpgradeRequest upgrade,
                          std::shared_ptr<FrameSource> source, const ServerContext& context,
                          ConnectionSlot slot);

}  // namespace vla::serve::detail
