// Whole-file reads, memory maps, and atomic writes.
//
// Files that matter are written atomically: the bytes go to a temporary file in the same
// directory, are flushed to disk, and the temporary is renamed over the target. A crash at any
// moment leaves either the old file or the new one, never a torn mix.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace vla {

// Reads a whole file; throws vla::Error (kIo) naming the path when it cannot.
std::string read_file(const std::filesystem::path& path);

// Writes `bytes` to `path` atomically (temp file + fsync + rename). Creates parent directories.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

// A read-only view of a file's bytes, memory-mapped copy-on-write: tensors built on it may be
// written to without touching the file. Shared so that views can keep the mapping alive.
class MappedFile {
 public:
  static std::shared_ptr<const MappedFile> open(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::span<const std::byte> bytes() const { return {data_, size_}; }
  const std::filesystem::path& path() const { return path_; }

 private:
  MappedFile(std::filesystem::path path, std::byte* data, std::size_t size);
  std::filesystem::path path_;
  std::byte* data_;
  std::size_t size_;
};

}  // namespace vla
