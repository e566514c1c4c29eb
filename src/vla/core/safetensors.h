// safetensors: the Hugging Face tensor file format, read and written without torch.
//
// Layout: an 8-byte little-endian u64 N, then N bytes of JSON header, then the data buffer.
// The header maps each tensor name to {"dtype", "shape", "data_offsets": [begin, end]} (offsets
// relative to the data buffer) plus an optional "__metadata__" object of string -> string.
//
// Reading validates the whole header before any tensor byte is looked at (docs/safetensors.md
// lists the rules); every violation is a vla::Error (kBadFile) naming the file, the rule and
// the tensor. A validated File hands out TensorViews: spans into the mapped file, never copies.
// safetensors_torch.h turns them into torch::Tensor.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vla/core/file_io.h"

namespace vla::safetensors {

// The largest header a reader accepts; bigger ones are treated as hostile, as upstream does.
inline constexpr std::uint64_t kMaxHeaderBytes = 100'000'000;

enum class Dtype { kF64, kF32, kF16, kBF16, kI64, kI32, kI16, kI8, kU8, kBool };
inline constexpr std::array<Dtype, 10> kAllDtypes = {
    Dtype::kF64, Dtype::kF32, Dtype::kF16, Dtype::kBF16, Dtype::kI64,
    Dtype::kI32, Dtype::kI16, Dtype::kI8,  Dtype::kU8,   Dtype::kBool};

// The header spelling ("F32", "BF16", "BOOL", ...).
std::string_view dtype_name(Dtype dtype);
// Bytes per element (BOOL is one byte holding 0 or 1).
std::size_t dtype_size(Dtype dtype);
// nullopt for a spelling this reader does not know.
std::optional<Dtype> dtype_from_name(std::string_view name);

// One tensor inside a validated buffer: row-major, little-endian elements.
struct TensorView {
  Dtype dtype = Dtype::kF32;
  std::vector<std::int64_t> shape;  // every dimension >= 0; empty for a scalar
  std::uint64_t data_begin = 0;     // offsets into the data buffer, as in the header
  std::uint64_t data_end = 0;
  std::span<const std::byte> bytes;  // exactly numel() * dtype_size(dtype) bytes

  std::int64_t numel() const;
};

// A validated safetensors buffer. Views point into the buffer it was parsed from: open() keeps
// the memory map alive for as long as the File (or a copy of mapping()) lives; parse() does not
// own its bytes, so the caller keeps them alive.
class File {
 public:
  // Maps `path` (copy-on-write, see MappedFile) and validates it. kIo when it cannot be read.
  static File open(const std::filesystem::path& path);
  // Validates bytes already in memory; `source` names them in error messages.
  static File parse(std::span<const std::byte> bytes, std::string source = "<memory>");

  const std::string& source() const { return source_; }
  // Sorted by name.
  const std::map<std::string, TensorView>& tensors() const { return tensors_; }
  bool contains(const std::string& name) const { return tensors_.count(name) != 0; }
  // kBadFile naming the file and the missing tensor when there is none of that name.
  const TensorView& tensor(const std::string& name) const;
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  // The mapping the views live in; null for parse().
  const std::shared_ptr<const MappedFile>& mapping() const { return mapping_; }
  // Where the data buffer starts in the file (8 + header length).
  std::uint64_t data_start() const { return data_start_; }

 private:
  File() = default;
  std::string source_;
  std::map<std::string, TensorView> tensors_;
  std::map<std::string, std::string> metadata_;
  std::shared_ptr<const MappedFile> mapping_;
  std::uint64_t data_start_ = 0;
};

// One tensor to write; `bytes` must hold exactly numel * dtype_size bytes, little-endian.
struct TensorData {
  std::string name;
  Dtype dtype = Dtype::kF32;
  std::vector<std::int64_t> shape;
  std::span<const std::byte> bytes;
};

// The file's bytes. Deterministic: the header lists tensors sorted by name (compact JSON), and
// is padded with spaces so the data buffer starts 8-byte aligned; tensors are laid out by
// decreasing element size, then name, so every tensor is aligned to its element size and can be
// loaded without a copy. kInvalidArgument for duplicate or reserved names, negative dimensions,
// or byte counts that do not match the shape.
std::string serialize(std::span<const TensorData> tensors,
                      const std::map<std::string, std::string>& metadata = {});

// serialize() written with write_file_atomic (temp file + fsync + rename).
void write(const std::filesystem::path& path, std::span<const TensorData> tensors,
           const std::map<std::string, std::string>& metadata = {});

}  // namespace vla::safetensors
