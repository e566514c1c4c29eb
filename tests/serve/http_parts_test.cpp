// The server's Beast-free parts: routing and its error mapping, access rules, metrics text,
// config validation, the bounded work queue, target splitting.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

#include "vla/core/error.h"
#include "vla/serve/access.h"
#include "vla/serve/metrics.h"
#include "vla/serve/router.h"
#include "vla/serve/server_config.h"
#include "vla/serve/web_assets.h"
#include "vla/serve/work_queue.h"

namespace vla::serve {
namespace {

Request make(std::string method, std::string target, std::string body = "") {
  Request r;
  r.method = std::move(method);
  split_target(target, r.target, r.query);
  r.body = std::move(body);
  r.headers["host"] = "127.0.0.1:8000";
  return r;
}

TEST(Router, DispatchesAndMapsErrors) {
  Router router;
  router.add({"GET", "/ok", [](const Request&) { return json_response("{}"); }});
  router.add({"POST", "/bad", [](const Request&) -> Response {
                throw_invalid_argument("field 'x' must be a number");
              }});
  router.add({"POST", "/boom", [](const Request&) -> Response {
                throw std::runtime_error("secret internal detail at 0xdeadbeef");
              }});
  EXPECT_EQ(router.dispatch(make("GET", "/ok")).status, 200);
  EXPECT_EQ(router.dispatch(make("GET", "/nope")).status, 404);
  const Response wrong_method = router.dispatch(make("POST", "/ok"));
  EXPECT_EQ(wrong_method.status, 405);
  EXPECT_EQ(wrong_method.headers.at("Allow"), "GET");
  const Response bad = router.dispatch(make("POST", "/bad"));
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.body, R"({"error":"field 'x' must be a number"})");
  const Response boom = router.dispatch(make("POST", "/boom"));
  EXPECT_EQ(boom.status, 500);
  EXPECT_EQ(boom.body.find("deadbeef"), std::string::npos);  // internals stay in the log
}

TEST(Target, SplitsAndDecodesQuery) {
  const Request r = make("GET", "/v1/camera?token=a%2Fb+c&x");
  EXPECT_EQ(r.target, "/v1/camera");
  EXPECT_EQ(r.query.at("token"), "a/b c");
  EXPECT_EQ(r.query.at("x"), "");
}

TEST(Access, TokenOriginAndHostRules) {
  const AccessPolicy open("", /*loopback_bind=*/true);
  EXPECT_FALSE(open.check(make("POST", "/v1/estop"), true).has_value());

  Request cross = make("POST", "/v1/estop");
  cross.headers["origin"] = "http://evil.example";
  EXPECT_EQ(open.check(cross, true)->status, 403);
  Request same = make("POST", "/v1/estop");
  same.headers["origin"] = "http://127.0.0.1:8000";
  EXPECT_FALSE(open.check(same, true).has_value());

  Request rebinding = make("GET", "/v1/status");
  rebinding.headers["host"] = "attacker.example:8000";
  EXPECT_EQ(open.check(rebinding, true)->status, 403);

  const AccessPolicy locked("s3cret", /*loopback_bind=*/false);
  Request no_token = make("POST", "/v1/estop");
  no_token.headers["host"] = "10.0.0.5:8000";
  EXPECT_EQ(locked.check(no_token, true)->status, 401);
  EXPECT_FALSE(locked.check(no_token, false).has_value());  // a route that needs none
  Request wrong = no_token;
  wrong.headers["authorization"] = "Bearer guess";
  EXPECT_EQ(locked.check(wrong, true)->status, 403);
  Request right = no_token;
  right.headers["authorization"] = "Bearer s3cret";
  EXPECT_FALSE(locked.check(right, true).has_value());
  Request openpi = no_token;
  openpi.headers["authorization"] = "Api-Key s3cret";
  EXPECT_FALSE(locked.check(openpi, true).has_value());
  Request query = make("GET", "/v1/camera?token=s3cret");
  query.headers["host"] = "10.0.0.5:8000";
  EXPECT_FALSE(locked.check(query, true).has_value());
}

TEST(Access, TokenComparisonAndLoopbackNames) {
  EXPECT_TRUE(tokens_equal("abc", "abc"));
  EXPECT_FALSE(tokens_equal("abc", "abd"));
  EXPECT_FALSE(tokens_equal("abc", "abcd"));
  EXPECT_TRUE(is_loopback_host("127.0.0.1"));
  EXPECT_TRUE(is_loopback_host("localhost"));
  EXPECT_TRUE(is_loopback_host("::1"));
  EXPECT_FALSE(is_loopback_host("0.0.0.0"));
  EXPECT_FALSE(is_loopback_host("192.168.1.2"));
  EXPECT_EQ(host_of("[::1]:8000"), "[::1]");
  EXPECT_EQ(host_of("localhost:1"), "localhost");
}

TEST(ServerConfig, RefusesPublicBindWithoutToken) {
  ServerConfig c;
  EXPECT_NO_THROW(c.validate());
  c.host = "0.0.0.0";
  try {
    c.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("token"), std::string::npos);
  }
  c.token = "t0ken";
  EXPECT_NO_THROW(c.validate());
  c.max_body_bytes = 10;
  EXPECT_THROW(c.validate(), Error);
}

TEST(Metrics, RendersPrometheusText) {
  Metrics m;
  m.set_help("vla_http_requests_total", "requests");
  m.increment("vla_http_requests_total", R"(route="/v1/act",code="200")");
  m.increment("vla_http_requests_total", R"(route="/v1/act",code="200")");
  m.observe("vla_act_infer_seconds", "", 0.003);
  m.add_gauge_source("vla_session", [] {
    return nlohmann::json{{"loop", {{"rate_hz", 50.0}}}, {"state", "running"}, {"ok", true}};
  });
  const std::string text = m.render();
  EXPECT_NE(text.find("# TYPE vla_http_requests_total counter"), std::string::npos);
  EXPECT_NE(text.find(R"(vla_http_requests_total{route="/v1/act",code="200"} 2)"),
            std::string::npos);
  EXPECT_NE(text.find(R"(vla_act_infer_seconds_bucket{le="0.0025"} 0)"), std::string::npos);
  EXPECT_NE(text.find(R"(vla_act_infer_seconds_bucket{le="0.005"} 1)"), std::string::npos);
  EXPECT_NE(text.find(R"(vla_act_infer_seconds_bucket{le="+Inf"} 1)"), std::string::npos);
  EXPECT_NE(text.find("vla_act_infer_seconds_count 1"), std::string::npos);
  EXPECT_NE(text.find("vla_session_loop_rate_hz 50"), std::string::npos);
  EXPECT_NE(text.find("vla_session_ok 1"), std::string::npos);
  EXPECT_EQ(text.find("running"), std::string::npos);  // strings are not gauges
  EXPECT_DOUBLE_EQ(m.counter_total("vla_http_requests_total"), 2.0);
}

TEST(WorkQueue, RunsJobsAndRefusesWhenFull) {
  WorkQueue q(1, 1);
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  std::atomic<int> ran{0};
  ASSERT_TRUE(q.try_submit([&] {
    gate.wait();
    ++ran;
  }));
  // The worker may not have taken the first job yet: fill until refused (capacity 1 + running).
  int accepted = 0;
  while (q.try_submit([&] { ++ran; })) ++accepted;
  EXPECT_LE(accepted, 1);
  release.set_value();
  for (int i = 0; i < 500 && ran.load() < 1 + accepted; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(ran.load(), 1 + accepted);
  q.stop();
  EXPECT_FALSE(q.try_submit([] {}));
}

TEST(WebAssets, EmbedsTheUi) {
  const WebAsset* index = find_web_asset("/");
  ASSERT_NE(index, nullptr);
  EXPECT_EQ(index->content_type, "text/html; charset=utf-8");
  EXPECT_NE(index->bytes.find("app.js"), std::string_view::npos);
  ASSERT_NE(find_web_asset("/app.js"), nullptr);
  ASSERT_NE(find_web_asset("/style.css"), nullptr);
  EXPECT_EQ(find_web_asset("/../etc/passwd"), nullptr);
  // No external network: nothing in the UI points at another host.
  for (const WebAsset& a : web_assets()) {
    EXPECT_EQ(a.bytes.find("https://"), std::string_view::npos) << a.path;
    EXPECT_EQ(a.bytes.find("http://"), std::string_view::npos) << a.path;
  }
}

}  // namespace
}  // namespace vla::serve
