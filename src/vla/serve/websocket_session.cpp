// The WebSocket side of the server (Beast): a request/reply session for the policy protocol
// and a push session for the camera. One of the two Beast translation units.
#include "vla/serve/websocket_session.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>

#include "vla/core/log.h"
#include "vla/serve/policy_protocol.h"

namespace vla::serve::detail {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;

std::uint64_t WebSocketRegistry::join(const std::shared_ptr<Member>& member) {
  std::uint64_t id = 0;
  bool tell = false;
  {
    std::lock_guard lock(mutex_);
    id = next_id_++;
    members_[id] = member;
    tell = shutting_down_;
  }
  if (tell) member->going_away();
  return id;
}

void WebSocketRegistry::leave(std::uint64_t id) {
  {
    std::lock_guard lock(mutex_);
    members_.erase(id);
  }
  left_.notify_all();
}

void WebSocketRegistry::shut_down() {
  std::vector<std::shared_ptr<Member>> open;
  {
    std::lock_guard lock(mutex_);
    shutting_down_ = true;
    for (const auto& [id, weak] : members_) {
      if (auto m = weak.lock()) open.push_back(std::move(m));
    }
  }
  // Outside the lock: a member whose last reference is dropped here leaves from its destructor.
  for (const auto& m : open) m->going_away();
}

bool WebSocketRegistry::wait_until_empty(std::chrono::steady_clock::duration timeout) {
  std::unique_lock lock(mutex_);
  return left_.wait_for(lock, timeout, [this] { return members_.empty(); });
}

namespace {

using WsStream = websocket::stream<beast::tcp_stream>;

const websocket::close_reason kGoingAway(websocket::close_code::going_away, "server shutting down");

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

// Timeouts, size limit and a Server header, the same for both kinds of session.
void configure(WsStream& ws, const ServerConfig& config) {
  // The WebSocket has its own timers; the TCP stream's must not fire underneath it.
  beast::get_lowest_layer(ws).expires_never();
  websocket::stream_base::timeout timeout;
  timeout.handshake_timeout = seconds(config.read_timeout_s);
  timeout.idle_timeout = seconds(config.ws_idle_timeout_s);
  timeout.keep_alive_pings = true;
  ws.set_option(timeout);
  ws.read_message_max(config.max_ws_message_bytes);
  ws.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "libvla"); }));
}

bool quiet_error(beast::error_code ec) {
  return ec == websocket::error::closed || ec == net::error::operation_aborted ||
         ec == net::error::eof || ec == net::error::connection_reset || ec == beast::error::timeout;
}

class MessageSession : public WebSocketRegistry::Member,
                       public std::enable_shared_from_this<MessageSession> {
 public:
  MessageSession(beast::tcp_stream stream, std::unique_ptr<MessageHandler> handler,
                 const ServerContext& context, ConnectionSlot slot)
      : ws_(std::move(stream)),
        handler_(std::move(handler)),
        context_(context),
        slot_(std::move(slot)) {}
  ~MessageSession() override {
    if (registry_id_) context_.websockets.leave(registry_id_);
  }

  void run(UpgradeRequest upgrade) {
    configure(ws_, context_.config);
    upgrade_ = std::move(upgrade);
    ws_.async_accept(upgrade_, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      // Only an accepted stream can be closed with a frame.
      self->registry_id_ = self->context_.websockets.join(self);
      if (self->closing_) return;
      if (auto hello = self->handler_->greeting()) {
        self->write(std::move(*hello));
      } else {
        self->read();
      }
    });
  }

 private:
  void read() {
    buffer_.clear();
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_read(ec);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      if (ec == websocket::error::message_too_big) {
        context_.metrics.increment("vla_ws_rejected_total", R"(reason="message_too_big")");
      } else if (!quiet_error(ec)) {
        log::debug("serve: WebSocket read failed: {}", ec.message());
      }
      return;  // Beast has sent the close frame (1009 for a too-big message)
    }
    auto data = std::make_shared<std::string>(beast::buffers_to_string(buffer_.data()));
    const bool binary = ws_.got_binary();
    auto self = shared_from_this();
    const bool queued = context_.work.try_submit([self, data, binary] {
      WsMessage reply = self->handler_->handle(*data, binary);
      net::post(self->ws_.get_executor(),
                [self, reply = std::move(reply)]() mutable { self->write(std::move(reply)); });
    });
    if (!queued) {
      context_.metrics.increment("vla_ws_rejected_total", R"(reason="queue_full")");
      write(WsMessage{false, error_frame("server busy: too many requests are queued; retry")});
    }
  }

 public:
  void going_away() override {
    net::dispatch(ws_.get_executor(), [self = shared_from_this()] {
      if (self->closing_) return;
      self->closing_ = true;
      // Beast allows a close beside the pending read or write; both then end with an error.
      self->ws_.async_close(kGoingAway, [self](beast::error_code) {});
    });
  }

 private:
  void write(WsMessage message) {
    if (closing_) return;  // a reply computed while the server began to stop
    out_ = std::move(message);
    ws_.binary(out_.binary);
    ws_.async_write(net::buffer(out_.data),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      if (ec || self->closing_) return;
                      self->read();
                    });
  }

  WsStream ws_;
  std::unique_ptr<MessageHandler> handler_;
  const ServerContext& context_;
  ConnectionSlot slot_;
  UpgradeRequest upgrade_;
  beast::flat_buffer buffer_;
  WsMessage out_;
  std::uint64_t registry_id_ = 0;
  bool closing_ = false;
};

class StreamSession : public WebSocketRegistry::Member,
                      public std::enable_shared_from_this<StreamSession> {
 public:
  StreamSession(beast::tcp_stream stream, std::shared_ptr<FrameSource> source,
                const ServerContext& context, ConnectionSlot slot)
      : ws_(std::move(stream)),
        timer_(ws_.get_executor()),
        source_(std::move(source)),
        context_(context),
        slot_(std::move(slot)) {}
  ~StreamSession() override {
    if (registry_id_) context_.websockets.leave(registry_id_);
  }

  void going_away() override {
    net::dispatch(ws_.get_executor(), [self = shared_from_this()] {
      if (self->closing_) return;
      self->closing_ = true;
      self->closed_ = true;  // no more frames
      self->timer_.cancel();
      self->ws_.async_close(kGoingAway, [self](beast::error_code) {});
    });
  }

  void run(UpgradeRequest upgrade) {
    configure(ws_, context_.config);
    // Viewers send nothing of interest; keep their messages small.
    ws_.read_message_max(4096);
    upgrade_ = std::move(upgrade);
    ws_.async_accept(upgrade_, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->registry_id_ = self->context_.websockets.join(self);
      if (self->closing_) return;
      self->ws_.binary(true);
      self->read();
      self->tick();
    });
  }

 private:
  // An outstanding read is what processes the peer's pings and close frame.
  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->closed_ = true;
        self->timer_.cancel();
        return;
      }
      self->buffer_.consume(self->buffer_.size());
      self->read();
    });
  }

  void tick() {
    timer_.expires_after(seconds(1.0 / context_.config.camera_fps));
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec || self->closed_) return;
      if (!self->writing_) self->send_newest();
      self->tick();
    });
  }

  void send_newest() {
    std::optional<Frame> frame;
    try {
      frame = source_->newer_than(last_id_);
    } catch (const std::exception& e) {
      log::warn("serve: camera frame unavailable: {}", e.what());
      return;
    }
    if (!frame || !frame->bytes) return;
    writing_ = true;
    last_id_ = frame->id;
    current_ = frame->bytes;
    ws_.async_write(net::buffer(*current_),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      self->writing_ = false;
                      if (ec) {
                        self->closed_ = true;
                        self->timer_.cancel();
                        return;
                      }
                      self->context_.metrics.increment("vla_camera_frames_sent_total");
                    });
  }

  WsStream ws_;
  net::steady_timer timer_;
  std::shared_ptr<FrameSource> source_;
  const ServerContext& context_;
  ConnectionSlot slot_;
  UpgradeRequest upgrade_;
  beast::flat_buffer buffer_;
  std::shared_ptr<const std::string> current_;  // the frame being written
  std::uint64_t last_id_ = 0;
  std::uint64_t registry_id_ = 0;
  bool writing_ = false;
  bool closed_ = false;
  bool closing_ = false;
};

}  // namespace

void run_message_websocket(beast::tcp_stream stream, UpgradeRequest upgrade,
                           std::unique_ptr<MessageHandler> handler, const ServerContext& context,
                           ConnectionSlot slot) {
  std::make_shared<MessageSession>(std::move(stream), std::move(handler), context, std::move(slot))
      ->run(std::move(upgrade));
}

void run_stream_websocket(beast::tcp_stream stream, UpgradeRequest upgrade,
                          std::shared_ptr<FrameSource> source, const ServerContext& context,
                          ConnectionSlot slot) {
  std::make_shared<StreamSession>(std::move(stream), std::move(source), context, std::move(slot))
      ->run(std::move(upgrade));
}

}  // namespace vla::serve::detail
