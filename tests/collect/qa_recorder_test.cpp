// The scene QA recorder (collect/qa_recorder.h): rows with their images, a torn append resumed
// to the bytes of an uninterrupted run, other options refused.
#include "vla/collect/qa_recorder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/data/qa_dataset.h"
#include "vla/sim/registry.h"

namespace vla::collect {
namespace {
namespace fs = std::filesystem;

using data::kQaCsvName;
using data::kQaImageDir;
using data::kQaRecordingName;
using data::qa_image_name;
using data::read_qa_csv;
using vla::testing::fresh_dir;

QaRecorderOptions small_options(int examples) {
  QaRecorderOptions o;
  o.examples = examples;
  o.questions_per_image = 3;
  o.seed = 5;
  o.env.image_width = 48;  // small images keep the software renderer quick
  o.env.image_height = 48;
  return o;
}

TEST(QaRecorder, WritesRowsWithImages) {
  const fs::path dir = fresh_dir("qa_rec");
  EXPECT_EQ(record_qa_dataset(dir, sim::find_world("nav"), small_options(8)), 8);
  const auto rows = read_qa_csv(dir / kQaCsvName);
  ASSERT_EQ(rows.size(), 8u);
  std::set<std::string> images;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].image_file_name, qa_image_name(static_cast<int>(i / 3)));
    images.insert(rows[i].image_file_name);
  }
  EXPECT_EQ(images.size(), 3u);  // 3 + 3 + 2 rows
  for (const auto& name : images) {
    const Image image = read_png(dir / kQaImageDir / name);
    EXPECT_EQ(image.width, 48);
    EXPECT_EQ(image.channels, 3);
  }
  EXPECT_TRUE(fs::exists(dir / kQaRecordingName));
}

// A run interrupted mid-append (torn last line) and resumed writes exactly the bytes of an
// uninterrupted run: no duplicate rows, no gaps; a finished folder is left alone; a folder
// recorded with other options is refused.
TEST(QaRecorder, ResumesWithoutDuplicates) {
  const fs::path whole = fresh_dir("qa_whole"), parts = fresh_dir("qa_parts");
  ASSERT_EQ(record_qa_dataset(whole, sim::find_world("nav"), small_options(7)), 7);
  ASSERT_EQ(record_qa_dataset(parts, sim::find_world("nav"), small_options(4)),
            4);  // stops inside scene 1
  {
    std::ofstream torn(parts / kQaCsvName, std::ios::app | std::ios::binary);
    torn << "qa_000001.png,Is there a soc";  // a crash mid-append
  }
  ASSERT_EQ(record_qa_dataset(parts, sim::find_world("nav"), small_options(7)), 7);
  EXPECT_EQ(read_file(whole / kQaCsvName), read_file(parts / kQaCsvName));
  const auto rows = read_qa_csv(parts / kQaCsvName);
  std::set<std::string> seen;
  for (const auto& r : rows) seen.insert(r.image_file_name + "|" + r.question);
  EXPECT_EQ(seen.size(), rows.size());
  for (int scene = 0; scene < 3; ++scene) {
    EXPECT_EQ(read_file(whole / kQaImageDir / qa_image_name(scene)),
              read_file(parts / kQaImageDir / qa_image_name(scene)));
  }
  const std::string before = read_file(parts / kQaCsvName);
  EXPECT_EQ(record_qa_dataset(parts, sim::find_world("nav"), small_options(7)), 7);
  EXPECT_EQ(read_file(parts / kQaCsvName), before);

  QaRecorderOptions other = small_options(9);
  other.seed = 6;
  EXPECT_THROW(record_qa_dataset(parts, sim::find_world("nav"), other), vla::Error);
  QaRecorderOptions bad = small_options(9);
  bad.questions_per_image = 0;
  EXPECT_THROW(record_qa_dataset(fresh_dir("qa_bad"), sim::find_world("nav"), bad), vla::Error);
}

}  // namespace
}  // namespace vla::collect
