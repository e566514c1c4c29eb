#include "vla/core/file_io.h"

#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"

namespace {

const std::filesystem::path kTmp = VLA_TEST_TMP_DIR;

TEST(FileIo, AtomicWriteReplacesAndLeavesNoTempFiles) {
  const auto dir = vla::testing::fresh_path("atomic");
  const auto path = dir / "nested" / "file.bin";
  vla::write_file_atomic(path, "first");
  vla::write_file_atomic(path, std::string("second\0with nul", 15));
  EXPECT_EQ(vla::read_file(path), std::string("second\0with nul", 15));
  int entries = 0;
  for (auto& e : std::filesystem::directory_iterator(dir / "nested")) entries += !e.is_directory();
  EXPECT_EQ(entries, 1);
}

TEST(FileIo, MappedFileSeesContentsAndIsCopyOnWrite) {
  const auto path = kTmp / "mapped.bin";
  vla::write_file_atomic(path, "abcdef");
  {
    auto mapped = vla::MappedFile::open(path);
    ASSERT_EQ(mapped->bytes().size(), 6u);
    EXPECT_EQ(static_cast<char>(mapped->bytes()[2]), 'c');
    // Writes through the private mapping never reach the file.
    const_cast<std::byte&>(mapped->bytes()[0]) = std::byte{'Z'};
  }
  EXPECT_EQ(vla::read_file(path), "abcdef");
}

TEST(FileIo, MissingFilesAreIoErrorsNamingThePath) {
  try {
    vla::read_file(kTmp / "does-not-exist");
    FAIL();
  } catch (const vla::Error& e) {
    EXPECT_EQ(e.category(), vla::ErrorCategory::kIo);
    EXPECT_NE(std::string(e.what()).find("does-not-exist"), std::string::npos);
  }
  EXPECT_THROW(vla::MappedFile::open(kTmp / "nope.bin"), vla::Error);
  EXPECT_THROW(vla::MappedFile::open(kTmp), vla::Error);  // a directory
}

}  // namespace
