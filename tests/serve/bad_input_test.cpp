// Numbers that are not finite, in both directions: a request carrying one (1e999 in /v1/act's
// state) is the client's error (400 naming the field); a policy computing one is the server's
// (500 on /v1/act, an error frame on the policy WebSocket), never an action on the wire: JSON
// would carry it as null, msgpack as a NaN float32.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <msgpack.hpp>
#include <nlohmann/json.hpp>
#include <vector>

#include "openpi_pack.h"
#include "serve_fixture.h"
#include "test_client.h"
#include "vla/core/error.h"
#include "vla/runtime/policy_source.h"
#include "vla/serve/json_body.h"

namespace vla::serve::testing {
namespace {

using json = nlohmann::json;

std::string act_body_with(const std::string& state_literal) {
  json j = {{"images", {{"front", png_base64(32, 32, 0)}}},
            {"instruction", "find the medical kit"},
            {"state", nullptr}};
  std::string body = j.dump();
  const std::string null_state = "\"state\":null";
  body.replace(body.find(null_state), null_state.size(), "\"state\":" + state_literal);
  return body;
}

std::string observation() {
  msgpack::sbuffer buf;
  Packer pk(buf);
  pk.pack_map(2);
  pk.pack(std::string("observation/image"));
  std::string data(static_cast<std::size_t>(24 * 32 * 3), '\0');
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>((i * 7) & 255);
  pack_ndarray(pk, "|u1", {24, 32, 3}, data);
  pk.pack(std::string("prompt"));
  pk.pack(std::string("go to the red ball"));
  return std::string(buf.data(), buf.size());
}

// A real policy source whose replies get `value` written into actions[0][1]: how a source that
// does not check (a remote policy, a future head) would hand the server a non-finite action.
class Overwriting : public runtime::ActionSource {
 public:
  Overwriting(std::shared_ptr<runtime::ActionSource> inner, double value)
      : inner_(std::move(inner)), value_(value) {}
  runtime::ActionSourceInfo info() const override { return inner_->info(); }
  runtime::ActionReply infer(const runtime::ActionRequest& request) override {
    runtime::ActionReply r = inner_->infer(request);
    r.actions.at(0).at(1) = value_;
    return r;
  }

 private:
  std::shared_ptr<runtime::ActionSource> inner_;
  double value_;
};

struct Served {
  std::unique_ptr<Server> server;
  int port = 0;
  ~Served() {
    if (server) server->stop();
  }
};

std::unique_ptr<Served> serve(std::shared_ptr<runtime::ActionSource> source) {
  auto s = std::make_unique<Served>();
  ServerConfig config;
  config.port = 0;
  s->server = std::make_unique<Server>(config, std::move(source), nullptr);
  s->server->start();
  s->port = s->server->port();
  return s;
}

TEST(BadInput, OutOfRangeStateNumberIsA400NamingTheField) {
  auto f = start_server({}, /*with_session=*/false);
  const std::vector<std::string> literals = {"[1e999]", "[0.5, -1e999]",
                                             "[1" + std::string(400, '0') + "]"};
  for (const std::string& literal : literals) {
    const HttpResult r = http_request(f->port, "POST", "/v1/act", act_body_with(literal));
    EXPECT_EQ(r.status, 400) << literal << ": " << r.body;
    EXPECT_NE(error_of(r).find("field 'state'"), std::string::npos) << literal << ": " << r.body;
    EXPECT_NE(error_of(r).find("outside the range of a double"), std::string::npos) << r.body;
  }
  // The server keeps serving.
  EXPECT_EQ(http_request(f->port, "POST", "/v1/act", act_body_with("null")).status, 200);
}

TEST(BadInput, OutOfRangeNumbersNameTheirNestedField) {
  auto message = [](const std::string& body) -> std::string {
    try {
      parse_json_object(body, {"images", "seed"});
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::kInvalidArgument) << body;
      return e.what();
    }
    return "<parsed>";
  };
  EXPECT_NE(message(R"({"images": {"front": 1e999}})").find("field 'images.front'"),
            std::string::npos)
      << message(R"({"images": {"front": 1e999}})");
  EXPECT_NE(message(R"({"images": {}, "seed": -1e999})").find("field 'seed'"), std::string::npos)
      << message(R"({"images": {}, "seed": -1e999})");
  EXPECT_EQ(message(R"({"images": {}, "seed": 1e-999})"), "<parsed>");  // underflow is 0
}

TEST(BadInput, NanPolicyActIsA500WithoutActions) {
  auto s = serve(nan_policy_source());
  const HttpResult r = http_request(s->port, "POST", "/v1/act", act_body_with("null"));
  EXPECT_EQ(r.status, 500) << r.body;
  EXPECT_EQ(r.body.find("actions"), std::string::npos) << r.body;
  EXPECT_EQ(r.body.find("null"), std::string::npos) << r.body;
}

TEST(BadInput, NanPolicyOnTheWebSocketIsAnErrorFrame) {
  auto s = serve(nan_policy_source());
  WsClient ws(s->port, "/v1/policy");
  ws.read();  // metadata
  ws.send_binary(observation());
  const WsFrame e = ws.read();
  EXPECT_FALSE(e.binary);
  EXPECT_EQ(e.data.rfind("error: ", 0), 0u) << e.data;
}

TEST(BadInput, NonFiniteReplyOfAnySourceIsRefusedWithItsPosition) {
  auto s = serve(std::make_shared<Overwriting>(runtime::load_policy_source(tiny_policy_dir()),
                                               std::numeric_limits<double>::quiet_NaN()));
  const HttpResult r = http_request(s->port, "POST", "/v1/act", act_body_with("null"));
  EXPECT_EQ(r.status, 500) << r.body;
  EXPECT_NE(error_of(r).find("non-finite action (actions[0][1] is NaN)"), std::string::npos)
      << r.body;

  WsClient ws(s->port, "/");
  ws.read();  // metadata
  ws.send_binary(observation());
  const WsFrame e = ws.read();
  EXPECT_FALSE(e.binary);
  EXPECT_NE(e.data.find("non-finite action (actions[0][1] is NaN)"), std::string::npos) << e.data;
}

// Finite as a double, Inf as the float32 the msgpack reply carries: refused there; JSON carries
// doubles, so /v1/act sends it.
TEST(BadInput, BeyondFloat32IsRefusedOnlyOnTheWebSocket) {
  auto s =
      serve(std::make_shared<Overwriting>(runtime::load_policy_source(tiny_policy_dir()), 1e39));
  const HttpResult r = http_request(s->port, "POST", "/v1/act", act_body_with("null"));
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(json::parse(r.body)["actions"][0][1].get<double>(), 1e39);

  WsClient ws(s->port, "/v1/policy");
  ws.read();  // metadata
  ws.send_binary(observation());
  const WsFrame e = ws.read();
  EXPECT_FALSE(e.binary);
  EXPECT_NE(e.data.find("beyond float32"), std::string::npos) << e.data;
}

}  // namespace
}  // namespace vla::serve::testing
