// What a WebSocket URL does, without Beast: the server's WebSocket sessions
// (websocket_session.cpp) call these.
//
//   MessageEndpoint — request/reply (the openpi policy protocol): open() makes the per-connection
//                     handler; its greeting() is sent first; every client message gets exactly
//                     one reply, computed on the worker pool (it may block), in order.
//   StreamEndpoint  — a server-push stream (the cameras): open() picks the FrameSource one
//                     connection watches from its upgrade request (e.g. ?name=wrist), or throws
//                     vla::Error (answered 404 before the upgrade) for one it does not serve.
//   FrameSource     — what such a connection sends: the session polls newer_than() at the
//                     stream's rate and sends what is new; a slow client skips frames instead of
//                     queueing them (latest frame wins), so memory stays bounded per viewer.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "vla/serve/http_message.h"

namespace vla::serve {

struct WsMessage {
  bool binary = true;
  std::string data;
};

class MessageHandler {
 public:
  virtual ~MessageHandler() = default;
  virtual std::optional<WsMessage> greeting() { return std::nullopt; }
  // Never throws: failures are answered as (text) error messages.
  virtual WsMessage handle(std::string_view data, bool binary) = 0;
};

class MessageEndpoint {
 public:
  virtual ~MessageEndpoint() = default;
  // `upgrade` is the HTTP request that opened the connection (already access-checked).
  virtual std::unique_ptr<MessageHandler> open(const Request& upgrade) = 0;
};

struct Frame {
  std::uint64_t id = 0;
  std::shared_ptr<const std::string> bytes;  // one JPEG
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The newest frame if its id is greater than `id`; nullopt otherwise (or before the first).
  virtual std::optional<Frame> newer_than(std::uint64_t id) = 0;
};

class StreamEndpoint {
 public:
  virtual ~StreamEndpoint() = default;
  // `upgrade` is the HTTP request that opened the connection (already access-checked).
  virtual std::shared_ptr<FrameSource> open(const Request& upgrade) = 0;
};

}  // namespace vla::serve
