// The server under attack, over real sockets: DNS-rebinding Host names, slow clients that never
// finish a request head (slowloris) while a well-behaved client and the 50 Hz control loop must
// carry on, and WebSocket clients told "going away" (1001) when the server stops.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>

#include "serve_fixture.h"
#include "slow_attack.h"
#include "test_client.h"

namespace vla::serve::testing {
namespace {

using json = nlohmann::json;

std::string minimal_act_body() {
  return json{{"images", {{"front", png_base64(32, 32, 0)}}},
              {"instruction", "find the medical kit"},
              {"seed", 1}}
      .dump();
}

TEST(ServeRebinding, NamesThatOnlyLookLoopbackAreRefusedOverASocket) {
  auto f = start_server();
  const std::string port = std::to_string(f->port);
  for (const std::string host :
       {"127.evil.com", "127.0.0.1.evil.com", "localhost.evil.com", "0x7f.1", "127.1"}) {
    for (const std::string authority : {host, host + ":" + port}) {
      // What a rebinding page sends: its own name as Host, and as Origin on a POST.
      EXPECT_EQ(http_request(f->port, "POST", "/v1/estop", "{}",
                             {{"Host", authority}, {"Origin", "http://" + authority}})
                    .status,
                403)
          << authority;
      EXPECT_EQ(http_request(f->port, "GET", "/v1/status", "", {{"Host", authority}}).status, 403)
          << authority;
      EXPECT_EQ(websocket_upgrade_status(f->port, "/v1/camera", {{"Host", authority}}), 403)
          << authority;
    }
  }
  // None of those got through to the robot.
  const HttpResult status = http_request(f->port, "GET", "/v1/status");
  ASSERT_EQ(status.status, 200);
  EXPECT_FALSE(json::parse(status.body)["safety"]["latched"].get<bool>());

  EXPECT_EQ(http_request(f->port, "GET", "/v1/status", "", {{"Host", "[::1]:" + port}}).status,
            200);
  EXPECT_EQ(http_request(f->port, "GET", "/v1/status", "", {{"Host", "localhost:" + port}}).status,
            200);
  // openpi's stock client connects to ws://0.0.0.0:PORT and sends no Origin.
  EXPECT_EQ(websocket_upgrade_status(f->port, "/", {{"Host", "0.0.0.0:" + port}}), 101);
  EXPECT_EQ(http_request(f->port, "GET", "/v1/status", "", {{"Host", "0.0.0.0:" + port}}).status,
            200);
  // A browser page opened at http://0.0.0.0:PORT sends its Origin: refused.
  EXPECT_EQ(http_request(f->port, "POST", "/v1/estop", "{}",
                         {{"Host", "0.0.0.0:" + port}, {"Origin", "http://0.0.0.0:" + port}})
                .status,
            403);
  EXPECT_EQ(
      websocket_upgrade_status(f->port, "/v1/camera",
                               {{"Host", "0.0.0.0:" + port}, {"Origin", "http://0.0.0.0:" + port}}),
      403);
}

TEST(ServeShutdown, OpenWebSocketsGetGoingAway) {
  auto f = start_server();
  WsClient policy(f->port, "/v1/policy");
  WsClient openpi_root(f->port, "/");
  WsClient camera(f->port, "/v1/camera");
  policy.read();  // metadata: the session is accepted and serving
  openpi_root.read();
  // Destroying the server as well as stopping it: without a close frame the clients would see
  // only the TCP connection end (close code 0), never wait forever.
  std::thread stopper([&] { f->server.reset(); });
  for (WsClient* c : {&policy, &openpi_root, &camera}) {
    bool closed = false;
    for (int i = 0; i < 1000 && !closed; ++i) {  // the camera may deliver frames first
      try {
        c->read();
      } catch (const std::runtime_error&) {
        closed = true;
      }
    }
    EXPECT_TRUE(closed);
    EXPECT_EQ(c->close_code(), 1001);
  }
  stopper.join();
}

TEST(ServeSlowloris, SlowHeadsDoNotStarveAWellBehavedClientNorTheControlLoop) {
  ServerConfig config;
  config.header_timeout_s = 2.0;  // shorter than the default (5 s): a 10 s attack sees 5 rounds
  auto f = start_server(config);
  ASSERT_EQ(http_request(f->port, "POST", "/v1/instruction", R"({"instruction": "go to the ball"})")
                .status,
            200);
  const auto ticks = [&] { return f->session->status().executor.control.ticks; };
  for (int i = 0; i < 100 && ticks() < 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(ticks(), 10) << "the control loop did not start";

  SlowHeaderAttack attack(f->port, 200, /*line_interval_s=*/0.5);
  for (int i = 0; i < 100 && attack.open_now() < 200; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto start = std::chrono::steady_clock::now();
  const std::int64_t ticks_before = ticks();
  const ProbeResult probe = run_probe(f->port, std::chrono::seconds(10), minimal_act_body());
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double loop_hz = static_cast<double>(ticks() - ticks_before) / elapsed_s;
  const SlowAttackStats stats = attack.stop();

  std::string failures;
  for (const auto& [what, n] : probe.failed) failures += what + " ×" + std::to_string(n) + "; ";
  std::printf(
      "slowloris: %d/%d ok, p50 %.1f / p99 %.1f ms, loop %.1f Hz, %lld attack connects, "
      "%.0f shed\n",
      probe.ok, probe.requests, probe.percentile_s(0.5) * 1e3, probe.percentile_s(0.99) * 1e3,
      loop_hz, static_cast<long long>(stats.connects),
      f->server->metrics().counter_total("vla_http_shed_total"));
  EXPECT_GE(stats.connects, 200);
  EXPECT_GE(stats.open_max, 64);  // at least as many as there are slots
  EXPECT_GT(f->server->metrics().counter_total("vla_http_shed_total"), 0.0);
  EXPECT_GE(probe.requests, 50);
  EXPECT_GE(probe.success_rate(), 0.95) << probe.ok << "/" << probe.requests << ": " << failures;
  EXPECT_LT(probe.percentile_s(0.99), 0.2) << "p50 " << probe.percentile_s(0.5) * 1e3 << " ms";
  EXPECT_GE(loop_hz, 45.0) << "the 50 Hz control loop fell behind under the attack";
}

}  // namespace
}  // namespace vla::serve::testing
