#include "vla/data/qa_dataset.h"

#include <algorithm>
#include <cstdio>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/data/csv.h"

namespace vla::data {
namespace {

namespace fs = std::filesystem;

bool plain_file_name(const std::string& name) {
  return !name.empty() && name != "." && name != ".." &&
         name.find_first_of("/\\") == std::string::npos;
}

void check_record(const QaRecord& r, std::size_t index) {
  const std::string where = "QA record " + std::to_string(index) + ": ";
  if (!plain_file_name(r.image_file_name)) {
    throw_invalid_argument(where + "image_file_name '" + r.image_file_name +
                           "' must be a plain file name");
  }
  for (const std::string* f : {&r.image_file_name, &r.question, &r.answer}) {
    if (f->find_first_of("\r\n") != std::string::npos) {
      throw_invalid_argument(where + "fields must not contain line breaks");
    }
  }
}

std::string row_text(const QaRecord& r) {
  return csv_row({r.image_file_name, r.question, r.answer});
}

}  // namespace

std::string qa_csv_line(const QaRecord& record, std::size_t index) {
  check_record(record, index);
  return row_text(record);
}

std::string qa_image_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "qa_%06d.png", index);
  return name;
}

void write_qa_csv(const fs::path& path, const std::vector<QaRecord>& records) {
  std::string text = std::string(kQaCsvHeader) + "\n";
  for (std::size_t i = 0; i < records.size(); ++i) {
    check_record(records[i], i);
    text += row_text(records[i]);
  }
  write_file_atomic(path, text);
}

std::vector<QaRecord> read_qa_csv(const fs::path& path) {
  const std::string text = read_file(path);
  std::vector<QaRecord> records;
  std::size_t start = 0;
  for (std::size_t line = 1; start < text.size(); ++line) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string row = text.substr(start, end - start);
    start = end + 1;
    if (!row.empty() && row.back() == '\r') row.pop_back();
    const std::string at = path.string() + ":" + std::to_string(line) + ": ";
    // Fields never hold line breaks, so an odd number of quotes is an unterminated field.
    if (std::count(row.begin(), row.end(), '"') % 2 != 0) {
      throw_bad_file(at + "unterminated quoted field");
    }
    const auto rows = parse_csv(row, at);
    if (line == 1) {
      if (rows.size() != 1 ||
          rows[0] != std::vector<std::string>{"image_file_name", "question", "answer"}) {
        throw_bad_file(at + "the header must be exactly '" + kQaCsvHeader + "'");
      }
      continue;
    }
    if (rows.size() != 1 || rows[0].size() != 3) {
      throw_bad_file(at + "expected 3 fields (image_file_name,question,answer), got " +
                     std::to_string(rows.empty() ? 0 : rows[0].size()));
    }
    QaRecord r{rows[0][0], rows[0][1], rows[0][2]};
    if (!plain_file_name(r.image_file_name)) {
      throw_bad_file(at + "image_file_name '" + r.image_file_name +
                     "' must be a plain file name inside images/");
    }
    if (r.question.empty() || r.answer.empty()) {
      throw_bad_file(at + "question and answer must not be empty");
    }
    records.push_back(std::move(r));
  }
  if (text.empty()) throw_bad_file(path.string() + ":1: empty file; expected the header");
  return records;
}

}  // namespace vla::data
