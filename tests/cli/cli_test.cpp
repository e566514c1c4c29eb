#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/run_vla.h"
#include "tests/support/temp_dir.h"

namespace {

using vla::testing::fresh_dir;
using vla::testing::run_vla;

TEST(Cli, HelpListsSubcommands) {
  const auto run = run_vla("--help");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("info"), std::string::npos) << run.output;
}

TEST(Cli, InfoNamesVersionsAndBlas) {
  const auto run = run_vla("info");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("libtorch"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("MuJoCo"), std::string::npos) << run.output;
  // scripts/setup installs OpenBLAS; reference BLAS here means a broken install.
  EXPECT_NE(run.output.find("BLAS           OpenBLAS"), std::string::npos) << run.output;
}

TEST(Cli, UnknownFlagExitsTwoWithOneLineMessage) {
  const auto run = run_vla("info --no-such-flag");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("no-such-flag"), std::string::npos) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
}

TEST(Cli, BadValueAndMissingSubcommandExitTwo) {
  EXPECT_EQ(run_vla("--log-level loud info").exit_code, 2);
  EXPECT_EQ(run_vla("").exit_code, 2);
  EXPECT_EQ(run_vla("no-such-command").exit_code, 2);
}

TEST(Cli, UnknownSubcommandExitsTwoNamingItEvenWithHelp) {
  for (const std::string args :
       {"replay", "replay --help", "--log-level warn replay --help", "replay -h"}) {
    const auto run = run_vla(args);
    EXPECT_EQ(run.exit_code, 2) << args << ": " << run.output;
    EXPECT_NE(run.output.find("unknown subcommand 'replay'"), std::string::npos)
        << args << ": " << run.output;
  }
  // Known subcommands and top-level help are unchanged.
  EXPECT_EQ(run_vla("info --help").exit_code, 0);
  EXPECT_EQ(run_vla("--log-level warn info --help").exit_code, 0);
  EXPECT_EQ(run_vla("--help").exit_code, 0);
}

// `--targets` picks the closed loop's targets and `--trace` writes a row per control step.
TEST(Cli, EvalTargetsAndTrace) {
  const auto dir = fresh_dir("cli_eval_trace");
  const auto run = run_vla(
      "eval --expert twist --closed-loop 1 --targets ball,medkit --width 32 "
      "--height 32 --gif-episodes 0 --trace " +
      (dir / "trace.csv").string() + " --out " + (dir / "report").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("success 2/2"), std::string::npos) << run.output;
  std::ifstream in(dir / "trace.csv");
  std::string line;
  int rows = 0, last_episode = -1;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("episode,step,", 0), 0u) << line;
  while (std::getline(in, line)) {
    ++rows;
    last_episode = std::stoi(line.substr(0, line.find(',')));
  }
  EXPECT_GT(rows, 2);
  EXPECT_EQ(last_episode, 1);  // two episodes: ball, medkit

  const auto bad = run_vla("eval --expert twist --closed-loop 1 --targets rocket --out " +
                           (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("rocket"), std::string::npos) << bad.output;
  const auto unwritable = run_vla(
      "eval --expert twist --closed-loop 1 --targets ball --width 32 --height 32 --trace "
      "/nonexistent-dir/t.csv --out " +
      (dir / "bad2").string());
  EXPECT_EQ(unwritable.exit_code, 1) << unwritable.output;
  EXPECT_NE(unwritable.output.find("/nonexistent-dir/t.csv"), std::string::npos)
      << unwritable.output;
}

TEST(Cli, RecordTargetsRejectsAnUnknownTarget) {
  const auto dir = fresh_dir("cli_record_targets");
  const auto run = run_vla(
      "record --task nav --episodes 1 --targets trash_bin --width 32 --height "
      "32 --out " +
      (dir / "ok").string());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find(": 1 (1 new successes)"), std::string::npos) << run.output;
  const auto bad =
      run_vla("record --task nav --episodes 1 --targets ball,sofa --out " + (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("sofa"), std::string::npos) << bad.output;
}

// `vla train --print-config` shows the recipe a `base:` chain and `--set` resolve to, and exits
// without training; a looping chain is an error that names it.
TEST(Cli, TrainPrintConfigResolvesTheBaseChain) {
  const auto dir = fresh_dir("cli_train_base");
  std::ofstream(dir / "root.yaml")
      << "data: {path: d}\noptim: {lr: 0.5, weight_decay: 0.25}\nsteps: 40\n";
  std::ofstream(dir / "round.yaml")
      << "base: root.yaml\noptim: {lr: 0.125}\nout: " << (dir / "never").string() << "\n";
  const auto run =
      run_vla("train --config " + (dir / "round.yaml").string() + " --print-config --set steps=7");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("lr: 0.125"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("weight_decay: 0.25"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("steps: 7"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "never"));  // printed, not trained

  std::ofstream(dir / "a.yaml") << "base: b.yaml\n";
  std::ofstream(dir / "b.yaml") << "base: a.yaml\n";
  const auto loop = run_vla("train --config " + (dir / "a.yaml").string() + " --print-config");
  EXPECT_NE(loop.exit_code, 0) << loop.output;
  EXPECT_NE(loop.output.find("loops"), std::string::npos) << loop.output;
  EXPECT_NE(loop.output.find("b.yaml"), std::string::npos) << loop.output;
}

}  // namespace
