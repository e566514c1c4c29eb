// The HTTP side of the server (Beast): listener, connection limit, request reading with size
// limits and timeouts, access checks, routing (inline or on the worker pool), and the hand-off
// of upgrade requests to websocket_session.cpp. One of the two Beast translation units.
#include "vla/serve/http_server.h"

#include <algorithm>
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <cctype>
#include <chrono>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/serve/access.h"
#include "vla/serve/http_message.h"
#include "vla/serve/websocket_session.h"
#include "vla/serve/work_queue.h"

namespace vla::serve {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

std::string_view sv(beast::string_view s) {
  return {s.data(), s.size()};
}

// Beast's message → the plain Request the router sees.
Request to_plain(const http::request<http::string_body>& req, const std::string& peer) {
  Request out;
  out.method = std::string(sv(req.method_string()));
  split_target(sv(req.target()), out.target, out.query);
  for (const auto& field : req)
    out.headers[ascii_lower(sv(field.name_string()))] = std::string(sv(field.value()));
  out.body = req.body();
  out.peer = peer;
  return out;
}

class HttpSession;

// Where a connection is in its request cycle; decides which one is shed when the server is full.
enum class Phase {
  kHead,      // no complete request head yet (fresh, or a next request begun): sheddable first
  kIdle,      // keep-alive, waiting for the next request's first byte: sheddable second
  kBusy,      // reading a body, handling, writing: never shed
  kUpgraded,  // a WebSocket: never shed
};

// One admitted TCP connection; lives as long as its slot (the HTTP session, then the WebSocket
// session it was handed to).
struct Connection {
  Phase phase = Phase::kHead;
  std::chrono::steady_clock::time_point since;  // when the phase began
  bool shed = false;
  std::weak_ptr<HttpSession> session;
};

// The admitted connections and the shedding rule. Slowloris-style clients never complete a
// request head; when all slots are taken, the newcomer gets the slot of the one that has gone
// longest without completing one, so slow clients cannot keep others out however many there
// are (and wherever they come from), while a client that sends its request promptly is
// through the head phase long before it is the oldest.
class ConnectionTable {
 public:
  struct Admission {
    std::shared_ptr<Connection> connection;  // null: refused (every slot busy or upgraded)
    std::shared_ptr<HttpSession> victim;     // to close, when one was shed for it
    Phase victim_phase = Phase::kHead;
  };

  Admission admit(int max_connections) {
    std::lock_guard lock(mutex_);
    Admission out;
    const int live = static_cast<int>(open_.size()) - shedding_;
    if (live >= max_connections) {
      // Shed connections count until their sessions end; bound them too.
      if (static_cast<int>(open_.size()) >= 2 * max_connections) return out;
      Connection* victim = oldest(Phase::kHead);
      if (!victim) victim = oldest(Phase::kIdle);
      if (!victim) return out;
      victim->shed = true;
      ++shedding_;
      out.victim = victim->session.lock();
      out.victim_phase = victim->phase;
    }
    auto* c = new Connection;
    c->since = std::chrono::steady_clock::now();
    open_.push_back(c);
    out.connection = std::shared_ptr<Connection>(c, [this](Connection* c) { release(c); });
    return out;
  }

  void attach(Connection& c, const std::shared_ptr<HttpSession>& session) {
    std::lock_guard lock(mutex_);
    c.session = session;
  }

  // False when the connection has been shed meanwhile (its owner then closes it).
  bool set_phase(Connection& c, Phase phase) {
    std::lock_guard lock(mutex_);
    if (c.shed) return false;
    c.phase = phase;
    c.since = std::chrono::steady_clock::now();
    return true;
  }

 private:
  Connection* oldest(Phase phase) const {
    Connection* best = nullptr;
    for (Connection* c : open_) {
      if (c->shed || c->phase != phase) continue;
      if (!best || c->since < best->since) best = c;
    }
    return best;
  }

  void release(Connection* c) {
    {
      std::lock_guard lock(mutex_);
      std::erase(open_, c);
      if (c->shed) --shedding_;
    }
    delete c;
  }

  std::mutex mutex_;
  std::vector<Connection*> open_;  // at most 2 × max_connections: a scan is cheap
  int shedding_ = 0;
};

}  // namespace

struct HttpServer::Impl {
  ServerConfig config;
  Router router;
  WebSocketRoutes websockets;
  Metrics& metrics;
  AccessPolicy access;
  // Declared before work and ioc: sessions still queued in either release their slots and
  // leave the registry when those are destroyed.
  ConnectionTable connections;
  detail::WebSocketRegistry websocket_sessions;
  WorkQueue work;
  detail::ServerContext context;
  net::io_context ioc;
  std::optional<tcp::acceptor> acceptor;
  std::vector<std::thread> threads;
  int bound_port = 0;
  bool running = false;

  Impl(ServerConfig c, Router r, WebSocketRoutes w, Metrics& m)
      : config(std::move(c)),
        router(std::move(r)),
        websockets(std::move(w)),
        metrics(m),
        access(config.token, config.loopback()),
        work(config.worker_threads, static_cast<std::size_t>(config.max_queued_jobs)),
        context{config, work, metrics, websocket_sessions},
        ioc(config.io_threads) {}

  void accept();
  void admit(tcp::socket socket);
};

namespace {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, HttpServer::Impl& server, std::shared_ptr<Connection> slot)
      : stream_(std::move(socket)), server_(server), slot_(std::move(slot)) {
    beast::error_code ec;
    const auto ep = stream_.socket().remote_endpoint(ec);
    if (!ec) peer_ = ep.address().to_string() + ":" + std::to_string(ep.port());
  }

  void start() {
    // The head deadline runs from accept: a connection that sends nothing is as slow as one
    // that sends its head a byte at a time.
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->read_header(); });
  }

  // Closes on the session's strand: the connection table gave its slot to a newcomer.
  void shed() {
    net::post(stream_.get_executor(), [self = shared_from_this()] { self->close(); });
  }

 private:
  const ServerConfig& config() const { return server_.config; }

  bool enter(Phase phase) {
    if (server_.connections.set_phase(*slot_, phase)) return true;
    close();  // shed meanwhile
    return false;
  }

  // Keep-alive: wait (idle_timeout_s) for the next request's first byte, then give its head
  // header_timeout_s like a fresh connection's.
  void next_request() {
    if (buffer_.size() > 0) {  // pipelined: already begun
      if (enter(Phase::kHead)) read_header();
      return;
    }
    if (!enter(Phase::kIdle)) return;
    stream_.expires_after(seconds(config().idle_timeout_s));
    stream_.async_read_some(buffer_.prepare(4096),
                            [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                              if (ec) return self->on_read_error(ec);
                              self->buffer_.commit(n);
                              if (self->enter(Phase::kHead)) self->read_header();
                            });
  }

  void read_header() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(config().max_header_bytes));
    parser_->body_limit(config().max_body_bytes);
    stream_.expires_after(seconds(config().header_timeout_s));
    http::async_read_header(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_header(ec); });
  }

  // Maps a read failure to an answer, or to a silent close when the peer went away.
  void on_read_error(beast::error_code ec) {
    if (ec == http::error::body_limit) {
      server_.metrics.increment("vla_http_rejected_total", R"(reason="body_too_large")");
      return reject(413, "request body exceeds the limit of " +
                             std::to_string(config().max_body_bytes) + " bytes");
    }
    if (ec == http::error::header_limit) {
      server_.metrics.increment("vla_http_rejected_total", R"(reason="header_too_large")");
      return reject(431, "request header exceeds the limit of " +
                             std::to_string(config().max_header_bytes) + " bytes");
    }
    if (ec == beast::error::timeout) {
      // beast::tcp_stream closes the socket when its timer fires, so a slow request cannot be
      // answered (408); it is counted and dropped. An idle keep-alive connection ends the same way.
      if (parser_ && parser_->got_some()) {
        server_.metrics.increment("vla_http_rejected_total", R"(reason="timeout")");
      }
      return close();
    }
    // Transport failures (the peer went away, mid-request or not, or the connection was shed
    // and closed under a pending read) are no malformed request: only HTTP parse errors are.
    static const auto& http_errors = http::make_error_code(http::error::end_of_stream).category();
    if (ec == http::error::end_of_stream || ec == http::error::partial_message ||
        ec.category() != http_errors) {
      return close();
    }
    server_.metrics.increment("vla_http_rejected_total", R"(reason="malformed")");
    reject(400, "malformed HTTP request: " + ec.message());
  }

  void on_header(beast::error_code ec) {
    if (ec) return on_read_error(ec);
    if (!enter(Phase::kBusy)) return;
    auto& req = parser_->get();
    if (beast::websocket::is_upgrade(req)) return upgrade();
    // curl and others wait for this before sending a large body.
    if (ascii_lower(sv(req[http::field::expect])) == "100-continue") {
      auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_, 11);
      return http::async_write(
          stream_, *cont, [self = shared_from_this(), cont](beast::error_code ec, std::size_t) {
            if (ec) return self->close();
            self->read_body();
          });
    }
    read_body();
  }

  void read_body() {
    stream_.expires_after(seconds(config().read_timeout_s));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (ec) return self->on_read_error(ec);
                       self->handle();
                     });
  }

  void handle() {
    const auto start = std::chrono::steady_clock::now();
    keep_alive_ = parser_->get().keep_alive();
    auto request = std::make_shared<Request>(to_plain(parser_->get(), peer_));
    parser_.reset();
    bool known = false;
    const Route* route = server_.router.find(request->method, request->target, &known);
    const std::string label = route ? route->path : "other";
    if (auto denied = server_.access.check(*request, route ? route->needs_token : false)) {
      return respond(std::move(*denied), label, start);
    }
    if (!route || !route->blocking) {
      return respond(route ? Router::run(*route, *request) : server_.router.dispatch(*request),
                     label, start);
    }
    auto self = shared_from_this();
    const bool queued = server_.work.try_submit([self, route, request, label, start] {
      Response res = Router::run(*route, *request);
      net::post(self->stream_.get_executor(), [self, res = std::move(res), label, start]() mutable {
        self->respond(std::move(res), label, start);
      });
    });
    if (!queued) {
      server_.metrics.increment("vla_http_rejected_total", R"(reason="queue_full")");
      Response busy = error_response(503, "server busy: too many requests are queued; retry");
      busy.headers["Retry-After"] = "1";
      respond(std::move(busy), label, start);
    }
  }

  void respond(Response r, const std::string& label, std::chrono::steady_clock::time_point start) {
    server_.metrics.increment("vla_http_requests_total",
                              "route=\"" + label + "\",code=\"" + std::to_string(r.status) + "\"");
    server_.metrics.observe(
        "vla_http_request_seconds", "route=\"" + label + "\"",
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    write(std::move(r), keep_alive_);
  }

  void write(Response r, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>();
    res->version(11);
    res->result(static_cast<unsigned>(r.status));
    res->set(http::field::server, "libvla");
    res->set(http::field::content_type, r.content_type);
    res->set("X-Content-Type-Options", "nosniff");
    if (r.content_type.starts_with("text/html")) {
      res->set("Content-Security-Policy",
               "default-src 'self'; img-src 'self' blob: data:; connect-src 'self' ws: wss:; "
               "frame-ancestors 'none'");
    }
    if (!r.headers.count("Cache-Control")) res->set(http::field::cache_control, "no-store");
    for (const auto& [name, value] : r.headers) res->set(name, value);
    res->keep_alive(keep_alive);
    res->body() = std::move(r.body);
    res->prepare_payload();
    stream_.expires_after(seconds(config().read_timeout_s));
    http::async_write(
        stream_, *res,
        [self = shared_from_this(), res, keep_alive](beast::error_code ec, std::size_t) {
          if (ec) return self->close();
          if (keep_alive) return self->next_request();
          self->close();
        });
  }

  // Answers and closes. The body (if any) is not read; a short bounded drain lets the client
  // receive the answer instead of a reset.
  void reject(int status, const std::string& message) {
    Response r = error_response(status, message);
    auto res = std::make_shared<http::response<http::string_body>>();
    res->version(11);
    res->result(static_cast<unsigned>(status));
    res->set(http::field::server, "libvla");
    res->set(http::field::content_type, r.content_type);
    res->keep_alive(false);
    res->body() = std::move(r.body);
    res->prepare_payload();
    stream_.expires_after(seconds(config().read_timeout_s));
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
                        if (ec) return self->close();
                        beast::error_code ignored;
                        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                        self->drained_ = 0;
                        self->stream_.expires_after(std::chrono::seconds(1));
                        self->drain();
                      });
  }

  void drain() {
    drain_buffer_.resize(64 * 1024);
    stream_.async_read_some(net::buffer(drain_buffer_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                              self->drained_ += n;
                              // A few hundred KB at most: never read a whole oversized body.
                              if (ec || self->drained_ > (512u << 10)) return self->close();
                              self->drain();
                            });
  }

  void upgrade() {
    const auto start = std::chrono::steady_clock::now();
    const Request request = to_plain(parser_->get(), peer_);
    const std::string path = request.target;
    if (auto denied = server_.access.check(request, /*needs_token=*/true)) {
      keep_alive_ = false;
      return respond(std::move(*denied), "websocket", start);
    }
    auto message = server_.websockets.message.find(path);
    auto stream = server_.websockets.streams.find(path);
    if (message == server_.websockets.message.end() && stream == server_.websockets.streams.end()) {
      keep_alive_ = false;
      return respond(error_response(404, "no WebSocket endpoint at " + path), "websocket", start);
    }
    std::shared_ptr<FrameSource> frames;
    if (message == server_.websockets.message.end()) {
      try {  // which stream of the path (a camera by name): unknown ones before the upgrade
        frames = stream->second->open(request);
      } catch (const Error& e) {
        keep_alive_ = false;
        return respond(error_response(404, e.what()), "websocket", start);
      }
    }
    if (!enter(Phase::kUpgraded)) return;
    server_.metrics.increment("vla_ws_connections_total", "path=\"" + path + "\"");
    detail::UpgradeRequest upgrade = parser_->release();
    if (message != server_.websockets.message.end()) {
      detail::run_message_websocket(std::move(stream_), std::move(upgrade),
                                    message->second->open(request), server_.context, slot_);
    } else {
      detail::run_stream_websocket(std::move(stream_), std::move(upgrade), std::move(frames),
                                   server_.context, slot_);
    }
  }

  void close() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    stream_.close();
  }

  beast::tcp_stream stream_;
  HttpServer::Impl& server_;
  std::shared_ptr<Connection> slot_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool keep_alive_ = true;
  std::vector<char> drain_buffer_;
  std::size_t drained_ = 0;
};

// Over the connection limit: a fixed answer written without waiting, then close.
void refuse_connection(tcp::socket& socket) {
  static const std::string kBusy =
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
      "Connection: close\r\nRetry-After: 1\r\nContent-Length: 47\r\n\r\n"
      "{\"error\":\"too many connections; retry shortly\"}";
  beast::error_code ec;
  socket.non_blocking(true, ec);
  net::write(socket, net::buffer(kBusy), ec);
  socket.shutdown(tcp::socket::shutdown_both, ec);
  socket.close(ec);
}

}  // namespace

void HttpServer::Impl::admit(tcp::socket socket) {
  ConnectionTable::Admission a = connections.admit(config.max_connections);
  if (!a.connection) {
    metrics.increment("vla_http_rejected_total", R"(reason="too_many_connections")");
    return refuse_connection(socket);
  }
  if (a.victim) {
    metrics.increment("vla_http_shed_total", a.victim_phase == Phase::kHead
                                                 ? R"(reason="incomplete_head")"
                                                 : R"(reason="idle_keep_alive")");
    a.victim->shed();
  }
  auto session = std::make_shared<HttpSession>(std::move(socket), *this, a.connection);
  connections.attach(*a.connection, session);
  session->start();
}

void HttpServer::Impl::accept() {
  // Never blocks: admission is a table lookup, a refusal a non-blocking write.
  acceptor->async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (ec) {
      if (ec == net::error::operation_aborted || !acceptor->is_open()) return;  // stop()
      log::warn("serve: accept failed: {}", ec.message());
    } else {
      admit(std::move(socket));
    }
    accept();
  });
}

HttpServer::HttpServer(ServerConfig config, Router router, WebSocketRoutes websockets,
                       Metrics& metrics) {
  config.validate();
  impl_ =
      std::make_unique<Impl>(std::move(config), std::move(router), std::move(websockets), metrics);
}

HttpServer::~HttpServer() {
  stop();
}

void HttpServer::start() {
  Impl& s = *impl_;
  if (s.running) return;
  beast::error_code ec;
  tcp::resolver resolver(s.ioc);
  const auto endpoints =
      resolver.resolve(s.config.host, std::to_string(s.config.port), tcp::resolver::passive, ec);
  if (ec || endpoints.empty()) {
    throw_io("cannot resolve the bind address '" + s.config.host + "': " + ec.message());
  }
  const tcp::endpoint endpoint = endpoints.begin()->endpoint();
  s.acceptor.emplace(net::make_strand(s.ioc));  // stop() closes it on its strand
  s.acceptor->open(endpoint.protocol(), ec);
  if (!ec) s.acceptor->set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor->bind(endpoint, ec);
  if (!ec) s.acceptor->listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    s.acceptor.reset();
    throw_io("cannot listen on " + s.config.host + ":" + std::to_string(s.config.port) + ": " +
             ec.message());
  }
  s.bound_port = s.acceptor->local_endpoint().port();
  s.running = true;
  s.accept();
  for (int i = 0; i < s.config.io_threads; ++i) {
    s.threads.emplace_back([&s] {
      for (;;) {
        try {
          s.ioc.run();
          return;
        } catch (const std::exception& e) {
          // A handler must never take the server down; log and keep serving.
          log::error("serve: I/O handler threw: {}", e.what());
        }
      }
    });
  }
}

void HttpServer::stop() {
  if (!impl_) return;
  Impl& s = *impl_;
  if (!s.running) return;
  s.running = false;
  // No new connections, then a close frame (1001) to every WebSocket, a bounded wait for their
  // handshakes, and only then the I/O threads end.
  std::promise<void> closed;
  net::post(s.acceptor->get_executor(), [&s, &closed] {
    beast::error_code ignored;
    s.acceptor->close(ignored);
    closed.set_value();
  });
  closed.get_future().wait();
  s.websocket_sessions.shut_down();
  if (!s.websocket_sessions.wait_until_empty(seconds(s.config.shutdown_timeout_s))) {
    log::debug("serve: some WebSockets did not finish their close handshake in {} s",
               s.config.shutdown_timeout_s);
  }
  s.ioc.stop();
  for (auto& t : s.threads) {
    if (t.joinable()) t.join();
  }
  s.threads.clear();
  beast::error_code ignored;
  if (s.acceptor) s.acceptor->close(ignored);  // the port is free once stop() returns
  // Workers may still post replies to the stopped context; it outlives them (members order).
  s.work.stop();
}

int HttpServer::port() const {
  return impl_->bound_port;
}
const ServerConfig& HttpServer::config() const {
  return impl_->config;
}

}  // namespace vla::serve
