// `vla eval --closed-loop` across processes: --workers N and ranks started by hand with RANK /
// WORLD_SIZE (as torchrun or a script on several hosts would) write the same results.json,
// report.md and GIF as one process, and leave no shard files behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/support/run_vla.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using vla::testing::fresh_dir;
using vla::testing::run_vla;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const std::string kEval =
    "eval --expert json --closed-loop 2 --held-out --width 24 --height 24 --max-steps 8 ";

void expect_same_report(const fs::path& a, const fs::path& b) {
  for (const char* f : {"results.json", "report.md", "episodes.gif"}) {
    ASSERT_TRUE(fs::exists(a / f)) << f;
    ASSERT_TRUE(fs::exists(b / f)) << f;
    EXPECT_EQ(read(a / f), read(b / f)) << f << " differs";
  }
  EXPECT_FALSE(fs::exists(b / "shards")) << "the shards are removed after the merge";
}

TEST(EvalWorkers, TwoWorkersWriteTheSerialReport) {
  const fs::path dir = fresh_dir("eval_workers");
  const auto one = run_vla(kEval + "--out " + (dir / "one").string());
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const auto two = run_vla(kEval + "--workers 2 --out " + (dir / "two").string());
  ASSERT_EQ(two.exit_code, 0) << two.output;
  expect_same_report(dir / "one", dir / "two");
}

// Rank 1 writes its shard and exits; rank 0 writes its own, finds every shard and merges.
TEST(EvalWorkers, RanksStartedByHandMergeOnRankZero) {
  const fs::path dir = fresh_dir("eval_ranks");
  const auto one = run_vla(kEval + "--out " + (dir / "one").string());
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const std::string env = "WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=29555 ";
  const std::string out = "--out " + (dir / "ranks").string();
  const std::string vla = VLA_BINARY;
  ASSERT_EQ(std::system(("RANK=1 " + env + vla + " " + kEval + out + " >/dev/null 2>&1").c_str()),
            0);
  EXPECT_TRUE(fs::exists(dir / "ranks" / "shards" / "shard_1.json"));
  EXPECT_FALSE(fs::exists(dir / "ranks" / "results.json")) << "only rank 0 writes the report";
  ASSERT_EQ(std::system(("RANK=0 " + env + vla + " " + kEval + out + " >/dev/null 2>&1").c_str()),
            0);
  expect_same_report(dir / "one", dir / "ranks");
}

TEST(EvalWorkers, WorkersWithoutClosedLoopOrWithATraceAreUsageErrors) {
  const fs::path dir = fresh_dir("eval_workers_bad");
  auto run = run_vla(kEval + "--workers 2 --trace " + (dir / "t.csv").string() + " --out " +
                     (dir / "x").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--trace"), std::string::npos) << run.output;
  run = run_vla("eval --expert json --workers 2 --out " + (dir / "y").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
}

}  // namespace
