#include "vla/data/frame_dataset.h"

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/data/csv.h"

namespace vla::data {

void write_frame_csv(const std::filesystem::path& path, const std::vector<FrameRecord>& records) {
  std::string text = std::string(kFrameCsvHeader) + "\n";
  for (const auto& r : records) text += csv_row({r.image_file_name, r.instruction, r.output});
  write_file_atomic(path, text);
}

std::vector<FrameRecord> read_frame_csv(const std::filesystem::path& path) {
  const auto rows = parse_csv(read_file(path), path.string());
  if (rows.empty() ||
      rows[0] != std::vector<std::string>{"image_file_name", "instruction", "output"}) {
    throw_bad_file(path.string() + ": the header must be exactly '" + kFrameCsvHeader + "'");
  }
  std::vector<FrameRecord> records;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].size() != 3) {
      throw_bad_file(path.string() + ": row " + std::to_string(i + 1) + " has " +
                     std::to_string(rows[i].size()) + " fields, expected 3");
    }
    records.push_back(FrameRecord{rows[i][0], rows[i][1], rows[i][2]});
  }
  return records;
}

}  // namespace vla::data
