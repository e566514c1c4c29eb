// A test hook on the one place libvla writes files (file_io.cpp: write_file_atomic and
// append_file_durably, which every dataset, episode, checkpoint and log writer goes through):
// it makes a write fail the way a full or failing disk does, so every writer's error path can be
// tested without mounting a small filesystem.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>

namespace vla {

enum class WriteStep { kWrite, kSync };

// Called before each write(2) of `bytes` bytes to `target` (the file being written, not its
// temporary) and before its fsync; returns 0 to let the step run or an errno value (ENOSPC,
// EIO) to fail it with.
using WriteFault =
    std::function<int(const std::filesystem::path& target, WriteStep step, std::size_t bytes)>;

// Installs `fault` for the whole process while the guard lives; tests only (not thread-safe
// against writes running while it is installed or removed). Guards do not nest.
class ScopedWriteFault {
 public:
  explicit ScopedWriteFault(WriteFault fault);
  ~ScopedWriteFault();
  ScopedWriteFault(const ScopedWriteFault&) = delete;
  ScopedWriteFault& operator=(const ScopedWriteFault&) = delete;
};

// A fault that lets `free_bytes` bytes through, then fails every write with ENOSPC: a disk that
// fills up part-way through a recording.
WriteFault disk_full_after(std::size_t free_bytes);

}  // namespace vla
