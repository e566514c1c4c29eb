// Per-test scratch space under the suite's temp dir: VLA_TEST_TMP_DIR (vla_add_test sets it to
// the suite's build folder + /tmp), or ::testing::TempDir() where a target does not define it.
// Names are the caller's: ctest runs every case in its own process, in parallel, so two cases of
// one suite must not pass the same name.
//
//   fresh_dir(name)   an empty directory (whatever was there is removed first)
//   fresh_path(name)  a path with nothing at it (removed if present) whose parent exists, for
//                     code that must create the directory itself
#pragma once

#include <filesystem>
#include <string>

#ifndef VLA_TEST_TMP_DIR
#include <gtest/gtest.h>
#endif

namespace vla::testing {

inline std::filesystem::path fresh_path(const std::string& name) {
#ifdef VLA_TEST_TMP_DIR
  const std::filesystem::path root = VLA_TEST_TMP_DIR;
#else
  const std::filesystem::path root = ::testing::TempDir();
#endif
  const std::filesystem::path path = root / name;
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path.parent_path());
  return path;
}

inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir = fresh_path(name);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace vla::testing
