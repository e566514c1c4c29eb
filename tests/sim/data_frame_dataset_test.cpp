#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/data/csv.h"
#include "vla/data/frame_dataset.h"

namespace vla::data {
namespace {
namespace fs = std::filesystem;

using vla::testing::fresh_dir;

TEST(Csv, QuotesCommasAndQuotesAndRoundTrips) {
  const std::vector<FrameRecord> records = {
      {"1.50_from_ball_67.png", "Go to the ball, slowly.",
       R"({"action": "move", "params": {"distance": 1.09}})"},
      {"no_medkit_1.png", "Say \"hi\"\nthen go",
       R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": false}})"}};
  const fs::path path = fresh_dir("csv") / "labels.csv";
  write_frame_csv(path, records);
  const std::string text = read_file(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "image_file_name,instruction,output");
  EXPECT_NE(text.find(R"("{""action"": ""move"")"), std::string::npos);
  EXPECT_EQ(read_frame_csv(path), records);
}

TEST(Csv, RejectsWrongHeaderAndShortRows) {
  const fs::path dir = fresh_dir("csv_bad");
  write_file_atomic(dir / "a.csv", "file,instruction,output\nx,y,z\n");
  EXPECT_THROW(read_frame_csv(dir / "a.csv"), vla::Error);
  write_file_atomic(dir / "b.csv", "image_file_name,instruction,output\nx,y\n");
  EXPECT_THROW(read_frame_csv(dir / "b.csv"), vla::Error);
  EXPECT_THROW(parse_csv("a,\"b\n", "c.csv"), vla::Error);
}

}  // namespace
}  // namespace vla::data
