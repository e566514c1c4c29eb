// run_vla: runs build/bin/vla (VLA_BINARY) with `args` through the shell and returns its exit code
// with stdout and stderr together, for the suites that test the binary itself (the target must
// define VLA_BINARY).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace vla::testing {

struct VlaRun {
  int exit_code;       // -1 when it did not exit normally
  std::string output;  // stdout and stderr together
};

inline VlaRun run_vla(const std::string& args) {
  const std::string command = std::string(VLA_BINARY) + " " + args + " 2>&1";
  std::FILE* pipe = popen(command.c_str(), "r");
  EXPECT_NE(pipe, nullptr) << command;
  std::string output;
  std::array<char, 4096> buffer{};
  while (pipe != nullptr && std::fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int status = pipe != nullptr ? pclose(pipe) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

}  // namespace vla::testing
