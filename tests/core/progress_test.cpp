#include "vla/core/progress.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace {

std::string run_plain(int steps) {
  char* buffer = nullptr;
  std::size_t size = 0;
  std::FILE* stream = open_memstream(&buffer, &size);
  {
    vla::ProgressBar::Options options;
    options.stream = stream;
    options.force_plain = true;
    options.plain_interval_s = 3600;  // only the first and the final line
    vla::ProgressBar bar("record", steps, options);
    for (int i = 0; i < steps; ++i) {
      bar.set_field("loss", 0.5);
      bar.advance();
    }
  }
  std::fclose(stream);
  std::string text(buffer, size);
  std::free(buffer);
  return text;
}

TEST(ProgressBar, PlainModeWritesWholeLinesWithoutControlCharacters) {
  const std::string text = run_plain(50);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  EXPECT_EQ(text.find('\033'), std::string::npos);
  // First advance and the destructor's final line.
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2) << text;
  EXPECT_NE(text.find("50/50 100%"), std::string::npos) << text;
  EXPECT_NE(text.find("loss=0.5"), std::string::npos) << text;
}

TEST(ProgressBar, StatusLineShowsCountsAndEta) {
  vla::ProgressBar::Options options;
  options.stream = std::fopen("/dev/null", "w");
  options.force_plain = true;
  vla::ProgressBar bar("train", 200, options);
  bar.advance(50);
  const auto line = bar.status_line();
  EXPECT_NE(line.find("50/200 25%"), std::string::npos) << line;
  EXPECT_NE(line.find("eta"), std::string::npos) << line;
  bar.finish();
  std::fclose(options.stream);
}

TEST(ProgressBar, FormatsDurations) {
  EXPECT_EQ(vla::format_duration(42), "42s");
  EXPECT_EQ(vla::format_duration(185), "3m05s");
  EXPECT_EQ(vla::format_duration(3720), "1h02m");
  EXPECT_EQ(vla::format_duration(-1), "?");
}

}  // namespace
