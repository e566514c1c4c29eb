#include "vla/data/qa_dataset.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::data {
namespace {
namespace fs = std::filesystem;

using vla::testing::fresh_dir;

TEST(QaCsv, RoundTripsWithExactHeader) {
  const std::vector<QaRecord> records = {
      {"qa_000000.png", "Where is the soccer ball?", "on the left, about 2 metres away"},
      {"qa_000000.png", "Say \"which\"", "a trash bin, a soccer ball and a medical kit"}};
  const fs::path path = fresh_dir("qa_csv") / "qa.csv";
  write_qa_csv(path, records);
  const std::string text = read_file(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "image_file_name,question,answer");
  EXPECT_NE(text.find(R"("on the left, about 2 metres away")"), std::string::npos);
  EXPECT_EQ(read_qa_csv(path), records);
  EXPECT_THROW(write_qa_csv(path, {{"a.png", "two\nlines", "x"}}), vla::Error);
  EXPECT_THROW(write_qa_csv(path, {{"../a.png", "q", "a"}}), vla::Error);
}

// Each malformed file fails with a message naming the file and the offending line.
TEST(QaCsv, MalformedFilesNameFileAndLine) {
  const fs::path dir = fresh_dir("qa_csv_bad");
  const std::string header = "image_file_name,question,answer\n";
  const struct {
    const char* name;
    std::string text;
    std::string expected;  // in the message, after the file name
  } cases[] = {
      {"header.csv", "image,question,answer\na.png,q,a\n", ":1: the header"},
      {"fields.csv", header + "a.png,q,a\nb.png,q\n", ":3: expected 3 fields"},
      {"quote.csv", header + "a.png,\"q,a\n", ":2: unterminated"},
      {"empty_answer.csv", header + "a.png,q,a\na.png,q,a\na.png,q,\n", ":4: question and answer"},
      {"path.csv", header + "../x.png,q,a\n", ":2: image_file_name"},
      {"blank.csv", header + "a.png,q,a\n\na.png,q,a\n", ":3: expected 3 fields"},
      {"nothing.csv", "", ":1: empty file"},
  };
  for (const auto& c : cases) {
    write_file_atomic(dir / c.name, c.text);
    try {
      read_qa_csv(dir / c.name);
      ADD_FAILURE() << c.name << " was accepted";
    } catch (const vla::Error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(std::string(c.name) + c.expected), std::string::npos)
          << c.name << ": " << message;
    }
  }
}

}  // namespace
}  // namespace vla::data
