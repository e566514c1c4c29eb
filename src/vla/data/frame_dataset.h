// The seed-001 frame dataset: PNG frames from the robot's front camera plus a CSV with exactly
// the columns image_file_name,instruction,output (output = the JSON command label).
//
//   DIR/labels.csv
//   DIR/images/1.50_from_ball_67.png, rotate_left_medkit_1.png, no_trash_bin_38.png, ...
//
// File names follow the seed's convention; image_file_name is relative to DIR/images.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace vla::data {

inline constexpr const char* kFrameCsvHeader = "image_file_name,instruction,output";
inline constexpr const char* kFrameCsvName = "labels.csv";
inline constexpr const char* kFrameImageDir = "images";

struct FrameRecord {
  std::string image_file_name;
  std::string instruction;
  std::string output;  // {"action": ..., "params": {...}}
  friend bool operator==(const FrameRecord&, const FrameRecord&) = default;
};

// Atomic write of the CSV (header + rows).
void write_frame_csv(const std::filesystem::path& path, const std::vector<FrameRecord>& records);
// Throws vla::Error (bad file) when the header is not exactly kFrameCsvHeader or a row does not
// have three fields, naming the file and line.
std::vector<FrameRecord> read_frame_csv(const std::filesystem::path& path);

}  // namespace vla::data
