// A small HTTP and WebSocket client for the server tests, written on Boost.Beast here in the
// test suite (not the server's code), so the tests exercise the server as any outside client
// would. Beast-free header; test_client.cpp is the only test file that compiles Beast.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <utility>

namespace vla::serve::testing {

struct HttpResult {
  int status = 0;
  std::string body;
  std::map<std::string, std::string> headers;  // lower-case names
};

// One request on a fresh connection to 127.0.0.1:port. Throws std::runtime_error when the
// connection fails.
HttpResult http_request(int port, const std::string& method, const std::string& target,
                        const std::string& body = "",
                        const std::map<std::string, std::string>& headers = {});

// Writes `raw` (a request head and whatever part of a body) and reads one response, without
// sending the rest: how a client sees a server refuse a body it has not finished sending.
HttpResult raw_exchange(int port, const std::string& raw);

struct WsFrame {
  bool binary = false;
  std::string data;
};

class WsClient {
 public:
  // Connects and upgrades; throws std::runtime_error with the HTTP status when refused.
  WsClient(int port, const std::string& target,
           const std::map<std::string, std::string>& headers = {});
  ~WsClient();
  void send_binary(const std::string& data);
  void send_text(const std::string& data);
  WsFrame read();  // throws std::runtime_error when the connection closed
  void close();
  // The code of the close frame the server sent (1001 going away, ...); 0 when none came.
  int close_code() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The HTTP status a WebSocket upgrade got (101 when accepted).
int websocket_upgrade_status(int port, const std::string& target,
                             const std::map<std::string, std::string>& headers = {});

// Polls `done` every `poll` until it holds or `seconds` have passed; whether it held in the end.
// The server acts on its own threads, so a test waits for a state rather than a fixed time.
template <class Pred>
bool eventually(Pred done, double seconds,
                std::chrono::milliseconds poll = std::chrono::milliseconds(50)) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(poll);
  }
  return done();
}

}  // namespace vla::serve::testing
