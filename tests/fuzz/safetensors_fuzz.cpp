// libFuzzer target for the safetensors reader (and, on what it accepts, the writer).
//
// Each input is tried two ways: as a whole file, and as a header text followed by an optional
// NUL and a data buffer, with the 8-byte length prefix computed here. The second way lets the
// fuzzer spend its time on header validation instead of guessing a matching length.
//
// A crash is: any sanitizer report, any exception other than vla::Error(kBadFile) from the
// reader, or an accepted file that breaks an invariant or does not survive a write/read trip.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "vla/core/error.h"
#include "vla/core/safetensors.h"

namespace {

using vla::safetensors::File;

void require(bool condition) {
  if (!condition) std::abort();
}

std::span<const std::byte> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

// Every view lies inside the buffer, has the byte count its shape says, and together they tile
// the data buffer.
void check_invariants(const File& file, std::span<const std::byte> bytes) {
  require(file.data_start() >= 8 && file.data_start() <= bytes.size());
  std::uint64_t covered = 0;
  for (const auto& [name, view] : file.tensors()) {
    require(view.numel() >= 0);
    require(view.bytes.size() ==
            static_cast<std::uint64_t>(view.numel()) * vla::safetensors::dtype_size(view.dtype));
    require(view.bytes.size() == view.data_end - view.data_begin);
    if (!view.bytes.empty()) {
      require(view.bytes.data() >= bytes.data() + file.data_start());
      require(view.bytes.data() + view.bytes.size() <= bytes.data() + bytes.size());
    }
    covered += view.bytes.size();
  }
  require(covered == bytes.size() - file.data_start());
}

// What the reader accepts, the writer reproduces: same tensors, same metadata, and writing the
// result again gives the same bytes.
void check_round_trip(const File& file) {
  std::vector<vla::safetensors::TensorData> tensors;
  for (const auto& [name, view] : file.tensors()) {
    tensors.push_back({name, view.dtype, view.shape, view.bytes});
  }
  const std::string written = vla::safetensors::serialize(tensors, file.metadata());
  const File reread = File::parse(as_bytes(written), "<fuzz rewrite>");
  require(reread.metadata() == file.metadata());
  require(reread.tensors().size() == file.tensors().size());
  for (const auto& [name, view] : file.tensors()) {
    const auto& again = reread.tensor(name);
    require(again.dtype == view.dtype && again.shape == view.shape);
    require(again.bytes.size() == view.bytes.size());
    require(view.bytes.empty() ||
            std::memcmp(again.bytes.data(), view.bytes.data(), view.bytes.size()) == 0);
  }
  std::vector<vla::safetensors::TensorData> again_tensors;
  for (const auto& [name, view] : reread.tensors()) {
    again_tensors.push_back({name, view.dtype, view.shape, view.bytes});
  }
  require(vla::safetensors::serialize(again_tensors, reread.metadata()) == written);
}

void run(std::span<const std::byte> bytes) {
  std::optional<File> file;
  try {
    file.emplace(File::parse(bytes, "<fuzz>"));
  } catch (const vla::Error& e) {
    require(e.category() == vla::ErrorCategory::kBadFile);
    return;
  }
  // Past the reader, nothing may throw: an escaping exception terminates, which is a crash.
  check_invariants(*file, bytes);
  check_round_trip(*file);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  run({reinterpret_cast<const std::byte*>(data), size});

  const auto* nul = static_cast<const std::uint8_t*>(std::memchr(data, 0, size));
  const std::size_t header_size = nul ? static_cast<std::size_t>(nul - data) : size;
  std::string file;
  for (int i = 0; i < 8; ++i) file.push_back(static_cast<char>((header_size >> (8 * i)) & 0xFF));
  file.append(reinterpret_cast<const char*>(data), header_size);
  if (nul) file.append(reinterpret_cast<const char*>(nul + 1), size - header_size - 1);
  run(as_bytes(file));
  return 0;
}
