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

namespace vla {
namespace {

std::string os_error(const std::string& what, const std::filesystem::path& path) {
  return what + " '" + path.string() + "': " + std::strerror(errno);
}

// Closes a file descriptor on scope exit so every error path below stays leak-free.
struct FdGuard {
  int fd;
  ~FdGuard() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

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
  if (ec) throw_io("cannot create directory '" + parent.string() + "': " + ec.message());

  // A random suffix keeps concurrent writers of the same target from sharing a temp file.
  std::random_device entropy;
  const auto tmp = parent / ("." + path.filename().string() + ".tmp" + std::to_string(entropy()));
  FdGuard guard{::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)};
  if (guard.fd < 0) throw_io(os_error("cannot create", tmp));
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(guard.fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string message = os_error("cannot write", tmp);
      ::unlink(tmp.c_str());
      throw_io(message);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(guard.fd) != 0) {
    const std::string message = os_error("cannot flush", tmp);
    ::unlink(tmp.c_str());
    throw_io(message);
  }
  ::close(guard.fd);
  guard.fd = -1;
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string message = os_error("cannot rename temp file onto", path);
    ::unlink(tmp.c_str());
    throw_io(message);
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
