// Durable appends for append-only files (CSV rows, logs): the bytes reach the disk before the
// call returns, or the file is left exactly as it was.
#pragma once

#include <filesystem>
#include <string_view>

namespace vla {

// Appends `bytes` to `path` (created when missing) and fsyncs it. On failure the file is cut
// back to its old length and vla::Error (kIo) names the path and the reason ("no space left on
// device").
void append_file_durably(const std::filesystem::path& path, std::string_view bytes);

}  // namespace vla
