// `vla board`'s endpoints (src/vla/serve/board_api.h) over a real BoardServer on port 0, driven
// by the suite's Beast client: runs found under RUNS_DIR, malformed lines skipped and counted,
// since= paging, lines appended (and half-written) while serving, a rewritten file read again,
// path traversal refused, the page served at "/".
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_client.h"
#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/serve/board_api.h"

namespace vla::serve {
namespace {

namespace fs = std::filesystem;
using testing::http_request;

std::string train_line(int step, const std::string& stage, double loss) {
  return nlohmann::json{{"step", step}, {"stage", stage},   {"loss", loss},
                        {"lr", 1e-3},   {"grad_norm", 0.5}, {"examples_per_s", 250.0}}
      .dump();
}

void append(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::app | std::ios::binary);
  out << text;
}

nlohmann::json get_json(int port, const std::string& target, int expect_status = 200) {
  const auto res = http_request(port, "GET", target);
  EXPECT_EQ(res.status, expect_status) << target << ": " << res.body;
  return nlohmann::json::parse(res.body);
}

class BoardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = vla::testing::fresh_dir(
        "board/" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_ / "alpha" / "checkpoints");
    fs::create_directories(dir_ / "sweep" / "beta");
    fs::create_directories(dir_ / "not_a_run");
    std::string a;
    for (int i = 1; i <= 5; ++i) a += train_line(i * 10, "pretrain", 2.0 / i) + "\n";
    a += "this is not json\n";
    a += "{\"step\": \"twelve\", \"loss\": 1}\n";  // step not a number: malformed
    a += "\n";                                     // blank: ignored, not counted
    a += R"({"step": 50, "stage": "pretrain", "val_loss": 0.9})"
         "\n";
    for (int i = 6; i <= 8; ++i) a += train_line(i * 10, "finetune", 1.0 / i) + "\n";
    append(dir_ / "alpha" / "metrics.jsonl", a);
    append(dir_ / "sweep" / "beta" / "metrics.jsonl", train_line(1, "", 3.0) + "\n");
    ServerConfig config;
    config.port = 0;
    server_ = std::make_unique<BoardServer>(config, dir_);
    server_->start();
    port_ = server_->port();
  }
  void TearDown() override { server_->stop(); }

  fs::path dir_;
  std::unique_ptr<BoardServer> server_;
  int port_ = 0;
};

TEST_F(BoardTest, ListsRunsWithPointsMalformedAndStages) {
  const nlohmann::json body = get_json(port_, "/v1/runs");
  const nlohmann::json& runs = body.at("runs");
  ASSERT_EQ(runs.size(), 2u) << body.dump();
  EXPECT_EQ(runs[0]["name"], "alpha");
  EXPECT_EQ(runs[0]["points"], 9);
  EXPECT_EQ(runs[0]["malformed"], 2);
  EXPECT_EQ(runs[0]["last_step"], 80);
  EXPECT_EQ(runs[0]["stages"], nlohmann::json({"pretrain", "finetune"}));
  EXPECT_EQ(runs[1]["name"], "sweep/beta");
  EXPECT_EQ(runs[1]["points"], 1);
}

TEST_F(BoardTest, MetricsRecordsAndSincePaging) {
  const nlohmann::json all = get_json(port_, "/v1/runs/metrics?run=alpha");
  EXPECT_EQ(all["total"], 9);
  EXPECT_EQ(all["next"], 9);
  EXPECT_EQ(all["malformed"], 2);
  ASSERT_EQ(all["records"].size(), 9u);
  EXPECT_EQ(all["records"][0]["step"], 10);
  EXPECT_DOUBLE_EQ(all["records"][0]["loss"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(all["records"][0]["examples_per_s"].get<double>(), 250.0);
  EXPECT_DOUBLE_EQ(all["records"][5]["val_loss"].get<double>(), 0.9);
  EXPECT_FALSE(all["records"][5].contains("loss"));
  EXPECT_EQ(all["records"][6]["stage"], "finetune");

  const nlohmann::json tail = get_json(port_, "/v1/runs/metrics?run=alpha&since=6");
  EXPECT_EQ(tail["since"], 6);
  EXPECT_EQ(tail["next"], 9);
  ASSERT_EQ(tail["records"].size(), 3u);
  EXPECT_EQ(tail["records"][0]["step"], 60);
  const nlohmann::json past = get_json(port_, "/v1/runs/metrics?run=alpha&since=100");
  EXPECT_EQ(past["records"].size(), 0u);
  EXPECT_EQ(past["next"], 9);
  EXPECT_EQ(get_json(port_, "/v1/runs/metrics?run=sweep/beta")["total"], 1);
}

TEST_F(BoardTest, ReadsAppendedLinesIncrementally) {
  EXPECT_EQ(get_json(port_, "/v1/runs/metrics?run=alpha")["next"], 9);
  const fs::path file = dir_ / "alpha" / "metrics.jsonl";
  append(file, train_line(90, "finetune", 0.1) + "\nnot json either\n" +
                   R"({"step": 100, "stage": "fine)");  // the last line is still being written
  nlohmann::json more = get_json(port_, "/v1/runs/metrics?run=alpha&since=9");
  EXPECT_EQ(more["total"], 10);
  EXPECT_EQ(more["malformed"], 3);
  ASSERT_EQ(more["records"].size(), 1u);
  EXPECT_EQ(more["records"][0]["step"], 90);
  append(file, "tune\", \"loss\": 0.05}\n");  // ... and now complete
  more = get_json(port_, "/v1/runs/metrics?run=alpha&since=10");
  EXPECT_EQ(more["total"], 11);
  EXPECT_EQ(more["malformed"], 3);
  ASSERT_EQ(more["records"].size(), 1u);
  EXPECT_EQ(more["records"][0]["step"], 100);
  const auto generation = more["generation"];

  // A resumed run rewrites the file (atomically: a new file) with fewer lines.
  const fs::path fresh = dir_ / "alpha" / "metrics.jsonl.tmp";
  append(fresh, train_line(10, "pretrain", 2.0) + "\n");
  fs::rename(fresh, file);
  more = get_json(port_, "/v1/runs/metrics?run=alpha&since=0");
  EXPECT_NE(more["generation"], generation);
  EXPECT_EQ(more["total"], 1);
  EXPECT_EQ(more["malformed"], 0);
}

TEST_F(BoardTest, NewRunsAppearWhileServing) {
  fs::create_directories(dir_ / "gamma");
  append(dir_ / "gamma" / "metrics.jsonl", train_line(1, "s", 1.0) + "\n");
  EXPECT_EQ(get_json(port_, "/v1/runs")["runs"].size(), 3u);
  EXPECT_EQ(get_json(port_, "/v1/runs/metrics?run=gamma")["total"], 1);
}

TEST_F(BoardTest, RefusesTraversalAndUnknownRuns) {
  for (const std::string name : {"..", "../alpha", "alpha/../..", "sweep/../../etc", "%2e%2e"}) {
    const auto res = http_request(port_, "GET", "/v1/runs/metrics?run=" + name);
    EXPECT_EQ(res.status, 400) << name << ": " << res.body;
    EXPECT_NE(res.body.find("path traversal"), std::string::npos) << res.body;
    EXPECT_NE(res.body.find(".."), std::string::npos) << res.body;
  }
  for (const std::string name : {"/etc", "%2fetc%2fpasswd"}) {
    const auto res = http_request(port_, "GET", "/v1/runs/metrics?run=" + name);
    EXPECT_EQ(res.status, 400) << name << ": " << res.body;
    EXPECT_NE(res.body.find("refused"), std::string::npos) << res.body;
  }
  auto res = http_request(port_, "GET", "/v1/runs/metrics?run=not_a_run");
  EXPECT_EQ(res.status, 404) << res.body;
  EXPECT_NE(res.body.find("not_a_run"), std::string::npos) << res.body;
  EXPECT_EQ(http_request(port_, "GET", "/v1/runs/metrics?run=alpha/checkpoints").status, 404);
  EXPECT_EQ(http_request(port_, "GET", "/v1/runs/metrics").status, 400);
  EXPECT_EQ(http_request(port_, "GET", "/v1/runs/metrics?run=alpha&since=-1").status, 400);
  EXPECT_EQ(http_request(port_, "GET", "/v1/runs/metrics?run=alpha&since=x").status, 400);
}

TEST_F(BoardTest, ServesTheBoardPage) {
  const auto page = http_request(port_, "GET", "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("board.js"), std::string::npos);
  EXPECT_EQ(http_request(port_, "GET", "/board.js").status, 200);
  EXPECT_EQ(http_request(port_, "GET", "/healthz").status, 200);
}

TEST(BoardSingleRun, RunsDirMayBeARun) {
  const fs::path dir = vla::testing::fresh_dir("board_single/my_run");
  append(dir / "metrics.jsonl", train_line(1, "s", 1.0) + "\n" + train_line(2, "s", 0.5) + "\n");
  ServerConfig config;
  config.port = 0;
  BoardServer server(config, dir);
  server.start();
  const nlohmann::json runs = get_json(server.port(), "/v1/runs")["runs"];
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["name"], "my_run");
  EXPECT_EQ(get_json(server.port(), "/v1/runs/metrics?run=my_run")["total"], 2);
  server.stop();
}

TEST(BoardSingleRun, RefusesAMissingDirectory) {
  ServerConfig config;
  config.port = 0;
  EXPECT_THROW(BoardServer(config, "/nonexistent/runs/dir"), vla::Error);
}

}  // namespace
}  // namespace vla::serve
