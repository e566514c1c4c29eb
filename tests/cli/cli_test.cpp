#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace {

struct Run {
  int exit_code;
  std::string output;  // stdout and stderr together
};

Run run_vla(const std::string& args) {
  const std::string command = std::string(VLA_BINARY) + " " + args + " 2>&1";
  std::FILE* pipe = popen(command.c_str(), "r");
  EXPECT_NE(pipe, nullptr);
  std::string output;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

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

}  // namespace
