// The scene QA dataset format (VLM pretraining: captioning + visual question answering on a
// world's images; the recorder is collect/qa_recorder.h):
//
//   DIR/qa.csv                image_file_name,question,answer
//   DIR/images/qa_000012.png  front camera, one image per scene, several questions each
//   DIR/qa_recording.json     the options the rows were drawn with (checked when resuming)
//
// Contract:
//  * The CSV header is exactly kQaCsvHeader; image_file_name is a plain file name relative to
//    DIR/images; no field holds a line break, so one row is one line (errors name the line).
//  * Row i belongs to scene i / questions_per_image, drawn from mix_seed(seed, scene); the same
//    options give byte-identical files.
//  * qa.csv is append-only: a scene's PNG is written atomically first, then its rows are
//    appended and fsynced. A crash leaves at most a torn last line, which resuming drops, so a
//    re-run continues at the first missing row with no duplicates and no gaps.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace vla::data {

inline constexpr const char* kQaCsvHeader = "image_file_name,question,answer";
inline constexpr const char* kQaCsvName = "qa.csv";
inline constexpr const char* kQaImageDir = "images";
inline constexpr const char* kQaRecordingName = "qa_recording.json";

struct QaRecord {
  std::string image_file_name;
  std::string question;
  std::string answer;
  friend bool operator==(const QaRecord&, const QaRecord&) = default;
};

// Atomic write of the whole CSV (header + rows). Throws vla::Error (invalid argument) for a
// field with a line break or an image name that is not a plain file name.
void write_qa_csv(const std::filesystem::path& path, const std::vector<QaRecord>& records);
// Throws vla::Error (bad file) naming the file and line: header not exactly kQaCsvHeader, a row
// without three fields, an empty field, an image name with a path in it, an unterminated quote.
std::vector<QaRecord> read_qa_csv(const std::filesystem::path& path);

// The image name of scene `index` ("qa_000012.png").
std::string qa_image_name(int index);

// Record `index`'s CSV line (with its line break), as write_qa_csv writes it; appenders use it.
// Throws vla::Error (invalid argument) naming the record, as write_qa_csv does.
std::string qa_csv_line(const QaRecord& record, std::size_t index);

}  // namespace vla::data
