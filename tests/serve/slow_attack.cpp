#include "slow_attack.h"

#include <algorithm>
#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <thread>

#include "test_client.h"

namespace vla::serve::testing {

namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

}  // namespace

struct SlowHeaderAttack::Impl {
  // One connection's life; a closed one is replaced by a new Attempt, so that handlers still
  // pending on the old socket find it finished and do nothing.
  struct Attempt : std::enable_shared_from_this<Attempt> {
    Impl& owner;
    tcp::socket socket;
    net::steady_timer timer;
    std::array<char, 512> in{};
    std::string out;
    bool answered_503 = false, finished = false, counted_open = false;
    int lines = 0;

    explicit Attempt(Impl& o) : owner(o), socket(o.ioc), timer(o.ioc) {}

    void start() {
      socket.async_connect(
          owner.endpoint, [self = shared_from_this()](boost::system::error_code ec) {
            if (self->finished || self->owner.stopping) return;
            if (ec) return self->finish(false);
            ++self->owner.stats_connects;
            self->counted_open = true;
            const int open = ++self->owner.open;
            int seen = self->owner.open_max.load();
            while (open > seen && !self->owner.open_max.compare_exchange_weak(seen, open)) {
            }
            self->send("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n");
            self->read();
            self->tick();
          });
    }

    void send(std::string text) {
      out = std::move(text);
      net::async_write(socket, net::buffer(out),
                       [self = shared_from_this()](boost::system::error_code, std::size_t) {});
    }

    void read() {
      socket.async_read_some(net::buffer(in), [self = shared_from_this()](
                                                  boost::system::error_code ec, std::size_t n) {
        if (self->finished) return;
        if (ec) return self->finish(true);
        if (std::string_view(self->in.data(), n).find(" 503 ") != std::string_view::npos) {
          self->answered_503 = true;
        }
        self->read();
      });
    }

    void tick() {
      timer.expires_after(owner.interval);
      timer.async_wait([self = shared_from_this()](boost::system::error_code ec) {
        if (ec || self->finished) return;
        ++self->owner.stats_lines;
        self->send("X-Slow-" + std::to_string(self->lines++) + ": a\r\n");
        self->tick();
      });
    }

    void finish(bool by_server) {
      finished = true;
      boost::system::error_code ignored;
      timer.cancel();
      socket.close(ignored);
      if (counted_open) --owner.open;
      if (by_server) {
        ++owner.stats_closed;
        if (answered_503) ++owner.stats_503;
      }
      if (owner.stopping) return;
      if (by_server) return std::make_shared<Attempt>(owner)->start();
      // Could not connect (the server is gone?): retry, but not in a tight loop.
      timer.expires_after(std::chrono::milliseconds(10));
      timer.async_wait([self = shared_from_this()](boost::system::error_code) {
        if (!self->owner.stopping) std::make_shared<Attempt>(self->owner)->start();
      });
    }
  };

  net::io_context ioc;
  tcp::endpoint endpoint;
  std::chrono::steady_clock::duration interval;
  std::thread thread;
  std::atomic<bool> stopping{false};
  std::atomic<int> open{0}, open_max{0};
  std::atomic<std::int64_t> stats_connects{0}, stats_closed{0}, stats_503{0}, stats_lines{0};
  bool joined = false;
};

SlowHeaderAttack::SlowHeaderAttack(int port, int connections, double line_interval_s)
    : impl_(std::make_unique<Impl>()) {
  impl_->endpoint =
      tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port));
  impl_->interval = seconds(line_interval_s);
  for (int i = 0; i < connections; ++i) std::make_shared<Impl::Attempt>(*impl_)->start();
  impl_->thread = std::thread([this] { impl_->ioc.run(); });
}

SlowHeaderAttack::~SlowHeaderAttack() {
  stop();
}

int SlowHeaderAttack::open_now() const {
  return impl_->open.load();
}

SlowAttackStats SlowHeaderAttack::stop() {
  Impl& s = *impl_;
  if (!s.joined) {
    s.stopping = true;
    s.ioc.stop();  // pending attempts are destroyed with the context: their sockets close
    if (s.thread.joinable()) s.thread.join();
    s.joined = true;
  }
  SlowAttackStats out;
  out.connects = s.stats_connects.load();
  out.closed_by_server = s.stats_closed.load();
  out.refused_503 = s.stats_503.load();
  out.lines_sent = s.stats_lines.load();
  out.open_max = s.open_max.load();
  return out;
}

double ProbeResult::percentile_s(double q) const {
  if (latencies_s.empty()) return 0.0;
  std::vector<double> v = latencies_s;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(q * static_cast<double>(v.size()));
  return v[std::min(v.size() - 1, rank)];
}

ProbeResult run_probe(int port, std::chrono::steady_clock::duration duration,
                      const std::string& act_body, std::chrono::steady_clock::duration pause) {
  ProbeResult out;
  const auto until = std::chrono::steady_clock::now() + duration;
  for (int i = 0; std::chrono::steady_clock::now() < until; ++i) {
    const auto start = std::chrono::steady_clock::now();
    std::string failure;
    try {
      const HttpResult r = i % 2 == 0 ? http_request(port, "GET", "/healthz")
                                      : http_request(port, "POST", "/v1/act", act_body);
      if (r.status != 200) failure = std::to_string(r.status);
    } catch (const std::exception& e) {
      failure = std::string("exception: ") + e.what();
    }
    out.latencies_s.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    ++out.requests;
    if (failure.empty()) {
      ++out.ok;
    } else {
      ++out.failed[failure];
    }
    std::this_thread::sleep_for(pause);
  }
  return out;
}

}  // namespace vla::serve::testing
