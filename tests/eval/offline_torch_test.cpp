// The seed-001 offline protocol end to end with a tiny untrained JSON policy on a hand-made frame
// dataset: the test split, k samples, validity and category bookkeeping, the report's plots,
// and clear failures for malformed datasets and non-JSON policies.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/support/temp_dir.h"
#include "tests/support/tiny_policy.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/data/frame_dataset.h"
#include "vla/data/split.h"
#include "vla/eval/offline_eval.h"
#include "vla/eval/report.h"

namespace vla::eval {
namespace {

namespace fs = std::filesystem;

using testing::fresh_dir;

// One label per category: not visible, left, right, centre, stop.
const char* const kCategoryLabels[] = {
    R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": false}})",
    R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": false}})",
    R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": true}})",
    R"({"action": "move", "params": {"distance": 1.5}})",
    R"({"action": "move", "params": {"distance": 0.0}})"};

// Ten frames, two of each label category.
fs::path make_frames(const std::string& name) {
  const fs::path dir = fresh_dir(name);
  std::vector<data::FrameRecord> rows;
  for (int i = 0; i < 10; ++i) {
    Image img(16, 16, 3);
    for (auto& p : img.pixels) p = static_cast<std::uint8_t>(25 * i);
    const std::string file = "frame_" + std::to_string(i) + ".png";
    write_png(dir / data::kFrameImageDir / file, img);
    rows.push_back({file, "go to the red ball", kCategoryLabels[i % 5]});
  }
  data::write_frame_csv(dir / data::kFrameCsvName, rows);
  return dir;
}

// 100 frames grouped by category, 20 of each, in the order recorders write them.
fs::path make_grouped_frames(const std::string& name) {
  const fs::path dir = fresh_dir(name);
  std::vector<data::FrameRecord> rows;
  Image img(8, 8, 3);
  for (int i = 0; i < 100; ++i) {
    const std::string file = "frame_" + std::to_string(i) + ".png";
    write_png(dir / data::kFrameImageDir / file, img);
    rows.push_back({file, "go to the red ball", kCategoryLabels[i / 20]});
  }
  data::write_frame_csv(dir / data::kFrameCsvName, rows);
  return dir;
}

OfflineConfig small() {
  OfflineConfig c;
  c.samples = 3;
  return c;
}

TEST(Offline, MaxFramesTakesASeededSubsetOfTheTestSplitNotItsFirstRows) {
  auto policy = testing::tiny_policy("json");
  OfflineConfig c = small();
  c.samples = 1;
  c.max_frames = 8;
  const OfflineResult r = run_offline(*policy, make_grouped_frames("offline_subset"), c);
  ASSERT_EQ(r.samples.size(), 8u);
  EXPECT_EQ(r.test_frames, 8u);
  const auto test = data::split_indices(100, 0.2, 42).test;  // 20 frames
  auto order = data::seeded_permutation(100, 42);
  std::vector<std::size_t> expected(order.begin(), order.begin() + 8);
  std::sort(expected.begin(), expected.end());
  std::set<std::string> categories;
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(r.samples[i].image_file_name, "frame_" + std::to_string(expected[i]) + ".png");
    EXPECT_TRUE(std::binary_search(test.begin(), test.end(), expected[i]));
    categories.insert(r.samples[i].label_category);
  }
  // The 8 lowest test indices would stop short of the last groups; a shuffled subset spans
  // more of the dataset.
  EXPECT_GT(expected.back(), test[7]);
  EXPECT_GE(categories.size(), 3u);
}

TEST(Offline, RunsTheSeedProtocolOnTheTestSplit) {
  auto policy = testing::tiny_policy("json");
  const fs::path frames = make_frames("offline_ok");
  int calls = 0;
  const OfflineResult r = run_offline(*policy, frames, small(), [&](int, int total) {
    ++calls;
    EXPECT_EQ(total, 2);
  });
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(r.dataset_frames, 10u);
  EXPECT_EQ(r.test_frames, 2u);
  ASSERT_EQ(r.samples.size(), 2u);
  // The frames evaluated are exactly the 80/20 seed-42 test split.
  const auto test = data::split_indices(10, 0.2, 42).test;
  EXPECT_EQ(r.samples[0].image_file_name, "frame_" + std::to_string(test[0]) + ".png");
  EXPECT_EQ(r.total_samples, 6);
  EXPECT_DOUBLE_EQ(r.json_validity(), 1.0);  // decoding is grammar-constrained
  EXPECT_DOUBLE_EQ(r.temperature, 0.7);      // the policy's
  int n = 0;
  for (const auto& [name, a] : r.per_category) n += a.n;
  EXPECT_EQ(n, 2);
  EXPECT_EQ(r.overall.n, 2);
  for (const auto& s : r.samples) {
    EXPECT_GE(s.votes, 1);
    EXPECT_LE(s.votes, 3);
    EXPECT_GE(s.riemannian, 0.0);
  }

  const fs::path out = fresh_dir("offline_report");
  EvalRun run;
  run.policy_dir = "tiny";
  run.head = "json";
  run.offline = r;
  write_report(out, run);
  for (const char* f :
       {"offline_distance_error.png", "offline_rotation_error.png", "offline_riemannian.png"}) {
    const Image img = read_png(out / f);
    EXPECT_EQ(img.width, 800) << f;
    EXPECT_EQ(img.height, 480) << f;
  }
  const nlohmann::json j = nlohmann::json::parse(read_file(out / "results.json"));
  EXPECT_EQ(j["offline"]["test_frames"], 2);
  EXPECT_EQ(j["offline"]["json_validity"], 1.0);
  EXPECT_EQ(j["offline"]["config"]["samples"], 3);
  EXPECT_EQ(j["offline"]["samples"].size(), 2u);
  EXPECT_TRUE(j["offline"]["per_category"].contains("not_visible"));
  EXPECT_FALSE(j.contains("closed_loop"));
}

TEST(Offline, MalformedDatasetsFailNamingTheProblem) {
  auto policy = testing::tiny_policy("json");
  const fs::path empty = fresh_dir("offline_missing");
  try {
    run_offline(*policy, empty, small());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("labels.csv"), std::string::npos) << e.what();
  }
  // A label that is not a command: the error names the file, row and column.
  const fs::path bad = make_frames("offline_bad_label");
  auto rows = data::read_frame_csv(bad / data::kFrameCsvName);
  for (auto& r : rows) r.output = "turn left please";
  data::write_frame_csv(bad / data::kFrameCsvName, rows);
  try {
    run_offline(*policy, bad, small());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile);
    EXPECT_NE(m.find("labels.csv"), std::string::npos) << m;
    EXPECT_NE(m.find("row"), std::string::npos) << m;
    EXPECT_NE(m.find("output"), std::string::npos) << m;
  }
  // A missing image.
  const fs::path gone = make_frames("offline_missing_image");
  for (int i = 0; i < 10; ++i) {
    fs::remove(gone / data::kFrameImageDir / ("frame_" + std::to_string(i) + ".png"));
  }
  EXPECT_THROW(run_offline(*policy, gone, small()), Error);
  // A bad header is the frame reader's error.
  const fs::path header = fresh_dir("offline_bad_header");
  write_file_atomic(header / data::kFrameCsvName, "a,b\n1,2\n");
  EXPECT_THROW(run_offline(*policy, header, small()), Error);
  // Config errors name the field.
  OfflineConfig zero = small();
  zero.samples = 0;
  try {
    run_offline(*policy, bad, zero);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("offline.samples"), std::string::npos) << e.what();
  }
}

TEST(Offline, NeedsAJsonPolicy) {
  auto flow = testing::tiny_policy("flow");
  try {
    run_offline(*flow, make_frames("offline_flow"), small());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"flow\""), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vla::eval
