#include "vla/eval/episode_claims.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <string>

#include "vla/core/error.h"

namespace vla::eval {
namespace {

constexpr int kSlots = 2;  // [0] next plan index to hand out, [1] episodes finished

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw Error(ErrorCategory::kIo,
              "episode claims " + path.string() + ": " + what + " (" + std::strerror(errno) + ")");
}

// Holds an exclusive flock for its lifetime.
class FileLock {
 public:
  FileLock(int fd, const std::filesystem::path& path) : fd_(fd) {
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) fail(path, "cannot lock");
    }
  }
  ~FileLock() { ::flock(fd_, LOCK_UN); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

}  // namespace

void EpisodeClaims::create(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot create");
  const std::array<std::int64_t, kSlots> zero{};
  const bool ok = ::pwrite(fd, zero.data(), sizeof zero, 0) == static_cast<ssize_t>(sizeof zero);
  ::close(fd);
  if (!ok) fail(path, "cannot write");
}

EpisodeClaims::EpisodeClaims(const std::filesystem::path& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) fail(path, "cannot open");
}

EpisodeClaims::~EpisodeClaims() {
  if (fd_ >= 0) ::close(fd_);
}

std::int64_t EpisodeClaims::add(int slot, std::int64_t delta) {
  const FileLock lock(fd_, path_);
  std::int64_t value = 0;
  const off_t at = static_cast<off_t>(slot * sizeof value);
  if (::pread(fd_, &value, sizeof value, at) != static_cast<ssize_t>(sizeof value)) {
    fail(path_, "cannot read (not made by EpisodeClaims::create?)");
  }
  const std::int64_t updated = value + delta;
  if (::pwrite(fd_, &updated, sizeof updated, at) != static_cast<ssize_t>(sizeof updated)) {
    fail(path_, "cannot write");
  }
  return value;
}

std::int64_t EpisodeClaims::next() {
  return add(0, 1);
}

std::int64_t EpisodeClaims::finished() {
  return add(1, 1) + 1;
}

bool EpisodeClaims::claims(int plan_index) {
  if (mine_ < plan_index) mine_ = next();
  return mine_ == plan_index;
}

}  // namespace vla::eval
