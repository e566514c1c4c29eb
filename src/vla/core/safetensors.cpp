#include "vla/core/safetensors.h"

#include <algorithm>
#include <bit>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "vla/core/error.h"

// The data buffer holds little-endian elements; views hand them out as they are.
static_assert(std::endian::native == std::endian::little, "safetensors views assume little-endian");

namespace vla::safetensors {
namespace {

using nlohmann::json;

constexpr std::size_t kLengthBytes = 8;
// Top-level object > entry object > shape array: anything nested deeper is not a safetensors
// header, and refusing it early bounds the parser's work on hostile input.
constexpr std::size_t kMaxNesting = 3;
constexpr const char* kEntryKeys = "an entry has exactly the keys dtype, shape, data_offsets";

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw_bad_file("safetensors '" + source + "': " + what);
}

std::string in_quotes(const std::string& name) {
  return "'" + name + "'";
}

std::string shape_string(const std::vector<std::int64_t>& shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(shape[i]);
  }
  return out + "]";
}

std::uint64_t read_u64_le(const std::byte* p) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < kLengthBytes; ++i) {
    value |= static_cast<std::uint64_t>(std::to_integer<std::uint8_t>(p[i])) << (8 * i);
  }
  return value;
}

void append_u64_le(std::string& out, std::uint64_t value) {
  for (std::size_t i = 0; i < kLengthBytes; ++i) {
    out.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
  }
}

// numel * element size, or nullopt when a partial product passes INT64_MAX. Bounding every
// partial product (not just the result) keeps TensorView::numel() and torch's own int64 size
// arithmetic free of overflow whatever the order of the dimensions.
std::optional<std::uint64_t> byte_count(const std::vector<std::int64_t>& shape, Dtype dtype) {
  constexpr auto kLimit = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  std::uint64_t count = dtype_size(dtype);
  for (const std::int64_t dim : shape) {
    if (__builtin_mul_overflow(count, static_cast<std::uint64_t>(dim), &count) || count > kLimit) {
      return {};
    }
  }
  return count;
}

// nlohmann keeps the last of duplicate keys silently, so duplicates are caught while parsing.
// The same callback tracks nesting, which also names the entry an error is in.
class HeaderParseGuard {
 public:
  explicit HeaderParseGuard(const std::string& source) : source_(source) {}

  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (open_.size() >= kMaxNesting) {
          fail(source_, "header nests deeper than a safetensors header can (" +
                            std::to_string(kMaxNesting) + " levels) in entry " +
                            in_quotes(current_entry_));
        }
        open_.push_back({event == json::parse_event_t::object_start, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!open_.empty()) open_.pop_back();
        break;
      case json::parse_event_t::key: {
        if (open_.empty()) break;
        const auto& key = parsed.get_ref<const std::string&>();
        if (!open_.back().keys.insert(key).second) {
          if (open_.size() == 1) fail(source_, "duplicate tensor name " + in_quotes(key));
          fail(source_,
               "duplicate key " + in_quotes(key) + " in entry " + in_quotes(current_entry_));
        }
        if (open_.size() == 1) current_entry_ = key;
        break;
      }
      case json::parse_event_t::value:
        break;
    }
    return true;
  }

 private:
  struct Open {
    bool is_object;
    std::set<std::string> keys;
  };
  const std::string& source_;
  std::vector<Open> open_;
  std::string current_entry_;
};

std::map<std::string, std::string> parse_metadata(const std::string& source, const json& value) {
  if (!value.is_object()) {
    fail(source,
         std::string("__metadata__ must be an object of strings, got ") + value.type_name());
  }
  std::map<std::string, std::string> metadata;
  for (const auto& [key, item] : value.items()) {
    if (!item.is_string()) {
      fail(source, "__metadata__ value for key " + in_quotes(key) + " is not a string (got " +
                       item.type_name() + ")");
    }
    metadata.emplace(key, item.get<std::string>());
  }
  return metadata;
}

// A JSON integer >= 0 that fits in int64, or nullopt.
std::optional<std::uint64_t> non_negative_integer(const json& value) {
  if (!value.is_number_unsigned()) return {};
  const auto number = value.get<std::uint64_t>();
  if (number > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return {};
  return number;
}

// Checks one header entry on its own; spans against each other are checked by the caller.
TensorView parse_entry(const std::string& source, const std::string& name, const json& entry,
                       std::uint64_t data_size) {
  const std::string where = "tensor " + in_quotes(name) + ": ";
  if (!entry.is_object()) {
    fail(source,
         where + "entry must be an object, got " + entry.type_name() + " (" + kEntryKeys + ")");
  }
  for (const auto& [key, unused] : entry.items()) {
    if (key != "dtype" && key != "shape" && key != "data_offsets") {
      fail(source, where + "unexpected key " + in_quotes(key) + " (" + kEntryKeys + ")");
    }
  }
  for (const char* key : {"dtype", "shape", "data_offsets"}) {
    if (!entry.contains(key)) {
      fail(source, where + "missing key '" + key + "' (" + kEntryKeys + ")");
    }
  }

  TensorView view;
  const json& dtype = entry["dtype"];
  if (!dtype.is_string()) fail(source, where + "dtype must be a string");
  const auto known = dtype_from_name(dtype.get_ref<const std::string&>());
  if (!known) {
    std::string names;
    for (const Dtype d : kAllDtypes)
      names += (names.empty() ? "" : ", ") + std::string(dtype_name(d));
    fail(source, where + "unknown dtype " + in_quotes(dtype.get<std::string>()) +
                     " (known: " + names + ")");
  }
  view.dtype = *known;

  const json& shape = entry["shape"];
  if (!shape.is_array()) fail(source, where + "shape must be an array of non-negative integers");
  for (const json& dim : shape) {
    const auto value = non_negative_integer(dim);
    if (!value) {
      fail(source, where + "shape must be an array of non-negative integers, got " + dim.dump());
    }
    view.shape.push_back(static_cast<std::int64_t>(*value));
  }

  const json& offsets = entry["data_offsets"];
  if (!offsets.is_array() || offsets.size() != 2 || !non_negative_integer(offsets[0]) ||
      !non_negative_integer(offsets[1])) {
    fail(source, where + "data_offsets must be [begin, end], two non-negative integers, got " +
                     offsets.dump());
  }
  view.data_begin = offsets[0].get<std::uint64_t>();
  view.data_end = offsets[1].get<std::uint64_t>();
  if (view.data_begin > view.data_end) {
    fail(source, where + "data_offsets begin " + std::to_string(view.data_begin) +
                     " is after end " + std::to_string(view.data_end));
  }
  if (view.data_end > data_size) {
    fail(source, where + "data_offsets end " + std::to_string(view.data_end) +
                     " is past the end of the data buffer (" + std::to_string(data_size) +
                     " bytes)");
  }

  const auto expected = byte_count(view.shape, view.dtype);
  if (!expected) {
    fail(source, where + "shape " + shape_string(view.shape) +
                     " has too many elements (its byte count overflows int64)");
  }
  const std::uint64_t span = view.data_end - view.data_begin;
  if (*expected != span) {
    fail(source, where + "shape " + shape_string(view.shape) + " x " +
                     std::string(dtype_name(view.dtype)) + " needs " + std::to_string(*expected) +
                     " bytes, which does not match the data_offsets span of " +
                     std::to_string(span) + " bytes");
  }
  return view;
}

// Spans must tile the data buffer: sorted by offset, each begins where the previous ended.
void check_spans_tile(const std::string& source, const std::map<std::string, TensorView>& tensors,
                      std::uint64_t data_size) {
  std::vector<std::tuple<std::uint64_t, std::uint64_t, const std::string*>> spans;
  spans.reserve(tensors.size());
  for (const auto& [name, view] : tensors)
    spans.emplace_back(view.data_begin, view.data_end, &name);
  std::sort(spans.begin(), spans.end());
  std::uint64_t cursor = 0;
  const std::string* previous = nullptr;
  for (const auto& [begin, end, name] : spans) {
    if (begin < cursor) {
      fail(source, "tensors " + in_quotes(*previous) + " and " + in_quotes(*name) +
                       " overlap: " + in_quotes(*name) + " data_offsets [" + std::to_string(begin) +
                       ", " + std::to_string(end) + ") begin before " + in_quotes(*previous) +
                       " ends at " + std::to_string(cursor));
    }
    if (begin > cursor) {
      fail(source, "gap in the data buffer: bytes [" + std::to_string(cursor) + ", " +
                       std::to_string(begin) + ") before tensor " + in_quotes(*name) +
                       " belong to no tensor");
    }
    cursor = end;
    previous = name;
  }
  if (cursor != data_size) {
    fail(source, std::to_string(data_size - cursor) + " trailing bytes after the last tensor" +
                     (previous ? " " + in_quotes(*previous) : std::string()) +
                     ": the data buffer has " + std::to_string(data_size) +
                     " bytes but the tensors cover " + std::to_string(cursor));
  }
}

}  // namespace

std::string_view dtype_name(Dtype dtype) {
  switch (dtype) {
    case Dtype::kF64:
      return "F64";
    case Dtype::kF32:
      return "F32";
    case Dtype::kF16:
      return "F16";
    case Dtype::kBF16:
      return "BF16";
    case Dtype::kI64:
      return "I64";
    case Dtype::kI32:
      return "I32";
    case Dtype::kI16:
      return "I16";
    case Dtype::kI8:
      return "I8";
    case Dtype::kU8:
      return "U8";
    case Dtype::kBool:
      return "BOOL";
  }
  return "?";
}

std::size_t dtype_size(Dtype dtype) {
  switch (dtype) {
    case Dtype::kF64:
    case Dtype::kI64:
      return 8;
    case Dtype::kF32:
    case Dtype::kI32:
      return 4;
    case Dtype::kF16:
    case Dtype::kBF16:
    case Dtype::kI16:
      return 2;
    case Dtype::kI8:
    case Dtype::kU8:
    case Dtype::kBool:
      return 1;
  }
  return 1;
}

std::optional<Dtype> dtype_from_name(std::string_view name) {
  for (const Dtype dtype : kAllDtypes) {
    if (dtype_name(dtype) == name) return dtype;
  }
  return {};
}

std::int64_t TensorView::numel() const {
  std::int64_t n = 1;
  for (const std::int64_t dim : shape) n *= dim;
  return n;
}

File File::parse(std::span<const std::byte> bytes, std::string source) {
  if (bytes.size() < kLengthBytes) {
    fail(source, "truncated header: the file has " + std::to_string(bytes.size()) +
                     " bytes, fewer than the 8-byte header length");
  }
  const std::uint64_t header_size = read_u64_le(bytes.data());
  if (header_size > kMaxHeaderBytes) {
    fail(source, "header length " + std::to_string(header_size) + " exceeds the 100 MB limit");
  }
  const std::uint64_t available = bytes.size() - kLengthBytes;
  if (header_size > available) {
    fail(source, "truncated header: header length " + std::to_string(header_size) +
                     " runs past the end of the file (" + std::to_string(available) +
                     " bytes follow the length)");
  }
  const char* header = reinterpret_cast<const char*>(bytes.data() + kLengthBytes);
  if (header_size == 0 || header[0] != '{') {
    fail(source, "header does not start with '{' (not a safetensors file?)");
  }

  json root;
  HeaderParseGuard guard(source);
  try {
    root = json::parse(header, header + header_size,
                       [&guard](int depth, json::parse_event_t event, json& parsed) {
                         return guard(depth, event, parsed);
                       });
  } catch (const json::exception& e) {
    fail(source, std::string("header is not valid JSON: ") + e.what());
  }
  // A '{' first and a successful parse leave an object; checked anyway for a clear message.
  if (!root.is_object()) fail(source, "header is not a JSON object");

  File file;
  file.source_ = std::move(source);
  file.data_start_ = kLengthBytes + header_size;
  const std::uint64_t data_size = available - header_size;
  for (const auto& [name, entry] : root.items()) {
    if (name == "__metadata__") {
      file.metadata_ = parse_metadata(file.source_, entry);
      continue;
    }
    file.tensors_.emplace(name, parse_entry(file.source_, name, entry, data_size));
  }
  check_spans_tile(file.source_, file.tensors_, data_size);

  // Only now, with every span proven in bounds, do views point at data.
  const std::byte* data = bytes.data() + file.data_start_;
  for (auto& [name, view] : file.tensors_) {
    view.bytes = {data + view.data_begin,
                  static_cast<std::size_t>(view.data_end - view.data_begin)};
  }
  return file;
}

File File::open(const std::filesystem::path& path) {
  auto mapping = MappedFile::open(path);
  File file = parse(mapping->bytes(), path.string());
  file.mapping_ = std::move(mapping);
  return file;
}

const TensorView& File::tensor(const std::string& name) const {
  const auto it = tensors_.find(name);
  if (it == tensors_.end()) {
    std::string some;
    std::size_t listed = 0;
    for (const auto& [known, unused] : tensors_) {
      if (listed++ == 5) {
        some += ", ...";
        break;
      }
      some += (some.empty() ? "" : ", ") + in_quotes(known);
    }
    fail(source_, "no tensor named " + in_quotes(name) + " (it has " +
                      std::to_string(tensors_.size()) + " tensors" +
                      (some.empty() ? "" : ": " + some) + ")");
  }
  return it->second;
}

std::string serialize(std::span<const TensorData> tensors,
                      const std::map<std::string, std::string>& metadata) {
  std::set<std::string_view> names;
  for (const TensorData& t : tensors) {
    const std::string where = "safetensors: tensor " + in_quotes(t.name) + ": ";
    if (t.name == "__metadata__") throw_invalid_argument(where + "the name is reserved");
    if (!names.insert(t.name).second) throw_invalid_argument(where + "duplicate tensor name");
    for (const std::int64_t dim : t.shape) {
      if (dim < 0)
        throw_invalid_argument(where + "negative dimension in shape " + shape_string(t.shape));
    }
    const auto expected = byte_count(t.shape, t.dtype);
    if (!expected || *expected != t.bytes.size()) {
      throw_invalid_argument(where + "shape " + shape_string(t.shape) + " x " +
                             std::string(dtype_name(t.dtype)) + " does not match the " +
                             std::to_string(t.bytes.size()) + " bytes given");
    }
  }

  // Largest elements first keeps every tensor aligned to its element size without padding
  // (the format forbids gaps); the name breaks ties so the bytes are deterministic.
  std::vector<const TensorData*> order;
  for (const TensorData& t : tensors) order.push_back(&t);
  std::sort(order.begin(), order.end(), [](const TensorData* a, const TensorData* b) {
    const std::size_t sa = dtype_size(a->dtype), sb = dtype_size(b->dtype);
    return sa != sb ? sa > sb : a->name < b->name;
  });

  json header = json::object();
  if (!metadata.empty()) header["__metadata__"] = metadata;
  std::uint64_t offset = 0;
  for (const TensorData* t : order) {
    const std::uint64_t end = offset + t->bytes.size();
    header[t->name] = {
        {"dtype", dtype_name(t->dtype)}, {"shape", t->shape}, {"data_offsets", {offset, end}}};
    offset = end;
  }
  std::string header_text;
  try {
    header_text = header.dump();
  } catch (const json::exception& e) {
    throw_invalid_argument(std::string("safetensors: a tensor name or metadata string is not "
                                       "valid UTF-8: ") +
                           e.what());
  }
  // Spaces are JSON whitespace, so the padding keeps the header valid while aligning the data.
  header_text.append(
      (kLengthBytes - (kLengthBytes + header_text.size()) % kLengthBytes) % kLengthBytes, ' ');

  std::string out;
  out.reserve(kLengthBytes + header_text.size() + offset);
  append_u64_le(out, header_text.size());
  out += header_text;
  for (const TensorData* t : order) {
    out.append(reinterpret_cast<const char*>(t->bytes.data()), t->bytes.size());
  }
  return out;
}

void write(const std::filesystem::path& path, std::span<const TensorData> tensors,
           const std::map<std::string, std::string>& metadata) {
  write_file_atomic(path, serialize(tensors, metadata));
}

}  // namespace vla::safetensors
