// Internal to the server: the WebSocket sessions that http_server.cpp hands an upgraded
// connection to. Includes Beast, so only http_server.cpp and websocket_session.cpp include it.
#pragma once

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>

#include "vla/serve/metrics.h"
#include "vla/serve/server_config.h"
#include "vla/serve/websocket_endpoint.h"
#include "vla/serve/work_queue.h"

namespace vla::serve::detail {

// The open WebSocket sessions, so that the server's stop() can send each a close frame
// (1001, going away) before its I/O threads end. Thread-safe.
class WebSocketRegistry {
 public:
  struct Member {
    virtual ~Member() = default;
    // Starts the closing handshake with 1001 on the session's own strand; idempotent.
    virtual void going_away() = 0;
  };
  // Registers an accepted session; once shut_down() has run, tells it to go away at once.
  // Returns the id to leave() with.
  std::uint64_t join(const std::shared_ptr<Member>& member);
  void leave(std::uint64_t id);  // from the session's destructor
  // Tells every member to go away, and every later joiner.
  void shut_down();
  // Until every member has left, at most `timeout`; false when some are still open.
  bool wait_until_empty(std::chrono::steady_clock::duration timeout);

 private:
  std::mutex mutex_;
  std::condition_variable left_;
  std::map<std::uint64_t, std::weak_ptr<Member>> members_;
  std::uint64_t next_id_ = 1;
  bool shutting_down_ = false;
};

// What every session needs from the server; outlives every session (the server joins its
// threads before destroying it).
struct ServerContext {
  const ServerConfig& config;
  WorkQueue& work;
  Metrics& metrics;
  WebSocketRegistry& websockets;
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
