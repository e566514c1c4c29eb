// fresh_dir: an empty per-test directory under the suite's temp dir (removed first if present).
#pragma once

#include <filesystem>
#include <string>

namespace vla::testing {

inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(VLA_TEST_TMP_DIR) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace vla::testing
