#include "vla/core/file_io.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "vla/core/error.h"
#include "vla/core/file_append.h"
#include "vla/core/os_error.h"
#include "vla/core/write_fault.h"

namespace vla {
namespace {

std::string os_error(const std::string& what, const std::filesystem::path& path) {
  return what + " '" + path.string() + "': " + os_reason(errno);
}

// Closes a file descriptor on scope exit so every error path below stays leak-free.
struct FdGuard {
  int fd;
  ~FdGuard() {
    if (fd >= 0) ::close(fd);
  }
};

WriteFault& installed_fault() {
  static WriteFault fault;
  return fault;
}

// The injected errno for this step, or 0 (no hook, or the hook lets it run).
int injected(const std::filesystem::path& target, WriteStep step, std::size_t bytes) {
  const WriteFault& fault = installed_fault();
  return fault ? fault(target, step, bytes) : 0;
}

// write(2) of all of `bytes`, retrying short writes and EINTR; false with errno set on failure.
bool write_all(int fd, const std::filesystem::path& target, std::string_view bytes) {
  std::size_t written = 0;
  while (written < bytes.size()) {
    if (const int error = injected(target, WriteStep::kWrite, bytes.size() - written)) {
      errno = error;
      return false;
    }
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    written += static_cast<std::size_t>(n);
  }
  return true;
}

bool sync(int fd, const std::filesystem::path& target) {
  if (const int error = injected(target, WriteStep::kSync, 0)) {
    errno = error;
    return false;
  }
  return ::fsync(fd) == 0;
}

}  // namespace

ScopedWriteFault::ScopedWriteFault(WriteFault fault) {
  installed_fault() = std::move(fault);
}
ScopedWriteFault::~ScopedWriteFault() {
  installed_fault() = nullptr;
}

WriteFault disk_full_after(std::size_t free_bytes) {
  auto left = std::make_shared<std::size_t>(free_bytes);
  return [left](const std::filesystem::path&, WriteStep step, std::size_t bytes) {
    if (step != WriteStep::kWrite) return 0;
    if (bytes > *left) {
      *left = 0;
      return ENOSPC;
    }
    *left -= bytes;
    return 0;
  };
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_io(os_error("cannot open", path));
  std::ostringstream out;
  out << in.rdbuf();
  if (in.bad()) throw_io(os_error("cannot read", path));
  return std::move(out).str();
}

void write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  const auto parent = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) throw_io("cannot create directory '" + parent.string() + "': " + os_reason(ec.value()));

  // A random suffix keeps concurrent writers of the same target from sharing a temp file.
  std::random_device entropy;
  const auto tmp = parent / ("." + path.filename().string() + ".tmp" + std::to_string(entropy()));
  FdGuard guard{::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)};
  if (guard.fd < 0) throw_io(os_error("cannot write", path));
  // Every failure names the target and removes the temporary: a failed write leaves the old
  // file (or none) in place and gives its space back.
  auto fail = [&](const std::string& what) {
    const std::string message = os_error(what, path);
    ::unlink(tmp.c_str());
    throw_io(message);
  };
  if (!write_all(guard.fd, path, bytes)) fail("cannot write");
  if (!sync(guard.fd, path)) fail("cannot write");
  const int fd = guard.fd;
  guard.fd = -1;
  if (::close(fd) != 0) fail("cannot write");
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename a temporary file onto");
  // The rename itself is durable only once the directory is synced; some file systems cannot
  // sync a directory (EINVAL), which leaves nothing to do.
  FdGuard dir{::open(parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)};
  if (dir.fd >= 0 && ::fsync(dir.fd) != 0 && errno != EINVAL) {
    throw_io(os_error("cannot sync the directory of", path));
  }
}

void append_file_durably(const std::filesystem::path& path, std::string_view bytes) {
  FdGuard guard{::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644)};
  if (guard.fd < 0) throw_io(os_error("cannot append to", path));
  struct stat info {};
  if (::fstat(guard.fd, &info) != 0) throw_io(os_error("cannot stat", path));
  if (!write_all(guard.fd, path, bytes) || !sync(guard.fd, path)) {
    const int error = errno;
    // Cut a partial append off so the file ends where the last complete one did.
    if (::ftruncate(guard.fd, info.st_size) == 0) ::fsync(guard.fd);
    errno = error;
    throw_io(os_error("cannot append to", path));
  }
}

std::shared_ptr<const MappedFile> MappedFile::open(const std::filesystem::path& path) {
  FdGuard guard{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (guard.fd < 0) throw_io(os_error("cannot open", path));
  struct stat info {};
  if (::fstat(guard.fd, &info) != 0) throw_io(os_error("cannot stat", path));
  if (!S_ISREG(info.st_mode)) throw_io("not a regular file: '" + path.string() + "'");
  const auto size = static_cast<std::size_t>(info.st_size);
  std::byte* data = nullptr;
  if (size > 0) {
    void* mapped = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE, guard.fd, 0);
    if (mapped == MAP_FAILED) throw_io(os_error("cannot map", path));
    data = static_cast<std::byte*>(mapped);
  }
  return std::shared_ptr<const MappedFile>(new MappedFile(path, data, size));
}

MappedFile::MappedFile(std::filesystem::path path, std::byte* data, std::size_t size)
    : path_(std::move(path)), data_(data), size_(size) {}

MappedFile::~MappedFile() {
  if (data_ != nullptr) ::munmap(data_, size_);
}

}  // namespace vla
