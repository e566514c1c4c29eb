#include "vla/core/safetensors.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::safetensors {
namespace {

namespace fs = std::filesystem;

std::span<const std::byte> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

std::string u64_le(std::uint64_t value) {
  std::string out;
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
  return out;
}

// A file from a header text and a data buffer, with the length prefix computed.
std::string make_file(const std::string& header, const std::string& data = "") {
  return u64_le(header.size()) + header + data;
}

fs::path tmp_path(const std::string& name) {
  const fs::path dir = fs::path(VLA_TEST_TMP_DIR) / "safetensors";
  fs::create_directories(dir);
  return dir / name;
}

// Deterministic bytes that are valid for every dtype (BOOL needs 0/1).
std::vector<std::byte> pattern(Dtype dtype, std::size_t count, unsigned seed) {
  std::vector<std::byte> bytes(count);
  std::uint32_t state = 2463534242u + seed;
  for (auto& b : bytes) {
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    b = static_cast<std::byte>(dtype == Dtype::kBool ? (state & 1) : (state & 0xFF));
  }
  return bytes;
}

TEST(SafetensorsDtype, NamesAndSizesRoundTrip) {
  for (const Dtype dtype : kAllDtypes) {
    EXPECT_EQ(dtype_from_name(dtype_name(dtype)), dtype) << dtype_name(dtype);
  }
  EXPECT_EQ(dtype_size(Dtype::kF64), 8u);
  EXPECT_EQ(dtype_size(Dtype::kBF16), 2u);
  EXPECT_EQ(dtype_size(Dtype::kBool), 1u);
  EXPECT_FALSE(dtype_from_name("F8_E4M3").has_value());
  EXPECT_FALSE(dtype_from_name("f32").has_value());
}

TEST(SafetensorsRoundTrip, EveryDtypeIsBitExactThroughAFile) {
  std::vector<std::vector<std::byte>> storage;
  std::vector<TensorData> tensors;
  unsigned seed = 0;
  for (const Dtype dtype : kAllDtypes) {
    const std::vector<std::int64_t> shape = {2, 3, static_cast<std::int64_t>(seed + 1)};
    storage.push_back(pattern(dtype, 6 * (seed + 1) * dtype_size(dtype), seed));
    tensors.push_back({"t_" + std::string(dtype_name(dtype)), dtype, shape, storage.back()});
    ++seed;
  }
  const std::map<std::string, std::string> metadata = {{"format", "pt"}, {"note", "é ✓"}};
  const fs::path path = tmp_path("every_dtype.safetensors");
  write(path, tensors, metadata);

  const File file = File::open(path);
  EXPECT_EQ(file.metadata(), metadata);
  ASSERT_EQ(file.tensors().size(), tensors.size());
  ASSERT_NE(file.mapping(), nullptr);
  const auto mapped = file.mapping()->bytes();
  for (const TensorData& expected : tensors) {
    const TensorView& view = file.tensor(expected.name);
    EXPECT_EQ(view.dtype, expected.dtype) << expected.name;
    EXPECT_EQ(view.shape, expected.shape) << expected.name;
    ASSERT_EQ(view.bytes.size(), expected.bytes.size()) << expected.name;
    EXPECT_EQ(std::memcmp(view.bytes.data(), expected.bytes.data(), view.bytes.size()), 0)
        << expected.name;
    // Views are spans of the mapping itself, not copies, and aligned to their element size.
    EXPECT_GE(view.bytes.data(), mapped.data());
    EXPECT_LE(view.bytes.data() + view.bytes.size(), mapped.data() + mapped.size());
    EXPECT_EQ((file.data_start() + view.data_begin) % dtype_size(view.dtype), 0u) << expected.name;
  }
}

TEST(SafetensorsRoundTrip, ScalarsEmptyTensorsAndEmptyFiles) {
  const std::vector<std::byte> four = pattern(Dtype::kF32, 4, 7);
  const std::vector<TensorData> tensors = {
      {"scalar", Dtype::kF32, {}, four},
      {"empty", Dtype::kI64, {0, 5}, {}},
  };
  const std::string bytes = serialize(tensors);
  const File file = File::parse(as_bytes(bytes));
  EXPECT_TRUE(file.tensor("scalar").shape.empty());
  EXPECT_EQ(file.tensor("scalar").numel(), 1);
  EXPECT_EQ(std::memcmp(file.tensor("scalar").bytes.data(), four.data(), 4), 0);
  EXPECT_EQ(file.tensor("empty").numel(), 0);
  EXPECT_TRUE(file.tensor("empty").bytes.empty());

  const std::string none = serialize(std::span<const TensorData>{});
  const File empty = File::parse(as_bytes(none));
  EXPECT_TRUE(empty.tensors().empty());
  EXPECT_TRUE(empty.metadata().empty());
}

TEST(SafetensorsWriter, BytesAreExactlyTheFormat) {
  const std::byte data[] = {std::byte{1}, std::byte{2}};
  const std::vector<TensorData> tensors = {{"a", Dtype::kU8, {2}, data}};
  const std::string header =
      R"({"__metadata__":{"k":"v"},"a":{"data_offsets":[0,2],"dtype":"U8","shape":[2]}})";
  ASSERT_EQ(header.size(), 78u);  // 8 + 78 = 86: two spaces align the data buffer to 88
  EXPECT_EQ(serialize(tensors, {{"k", "v"}}), make_file(header + "  ", "\x01\x02"));
}

TEST(SafetensorsWriter, OutputIsDeterministicAndAligned) {
  const auto f64 = pattern(Dtype::kF64, 8 * 3, 1);
  const auto u8 = pattern(Dtype::kU8, 3, 2);
  const auto f16 = pattern(Dtype::kF16, 2 * 5, 3);
  const auto i32 = pattern(Dtype::kI32, 4 * 2, 4);
  const std::vector<TensorData> forward = {{"b_u8", Dtype::kU8, {3}, u8},
                                           {"a_f64", Dtype::kF64, {3}, f64},
                                           {"d_f16", Dtype::kF16, {5}, f16},
                                           {"c_i32", Dtype::kI32, {2}, i32}};
  const std::vector<TensorData> backward(forward.rbegin(), forward.rend());
  const std::string bytes = serialize(forward);
  EXPECT_EQ(bytes, serialize(backward));

  const File file = File::parse(as_bytes(bytes));
  EXPECT_EQ(file.data_start() % 8, 0u);
  for (const auto& [name, view] : file.tensors()) {
    EXPECT_EQ(view.data_begin % dtype_size(view.dtype), 0u) << name;
  }
  // Largest elements first: f64, i32, f16, u8.
  EXPECT_EQ(file.tensor("a_f64").data_begin, 0u);
  EXPECT_EQ(file.tensor("c_i32").data_begin, 24u);
  EXPECT_EQ(file.tensor("d_f16").data_begin, 32u);
  EXPECT_EQ(file.tensor("b_u8").data_begin, 42u);
}

TEST(SafetensorsWriter, RejectsBadTensors) {
  const auto four = pattern(Dtype::kU8, 4, 0);
  const auto expect_invalid = [](const std::vector<TensorData>& tensors, const std::string& words) {
    try {
      serialize(tensors);
      ADD_FAILURE() << "accepted; expected: " << words;
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::kInvalidArgument) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expect_invalid({{"x", Dtype::kU8, {4}, four}, {"x", Dtype::kU8, {4}, four}},
                 "duplicate tensor name");
  expect_invalid({{"__metadata__", Dtype::kU8, {4}, four}}, "reserved");
  expect_invalid({{"x", Dtype::kF32, {4}, four}}, "does not match");
  expect_invalid({{"x", Dtype::kU8, {-4}, four}}, "negative dimension");
  expect_invalid({{"bad\xff", Dtype::kU8, {4}, four}}, "UTF-8");
}

struct Malformed {
  const char* label;
  std::string bytes;
  std::string rule;    // words the message must contain
  std::string tensor;  // the tensor the message must name, if any
};

std::vector<Malformed> malformed_corpus() {
  const std::string f32x2 = R"({"dtype":"F32","shape":[2],"data_offsets":[0,8]})";
  const std::string eight(8, '\0');
  return {
      {"length shorter than 8 bytes", std::string("\x10\x00\x00", 3), "truncated header", ""},
      {"header runs past the end", u64_le(100) + "{\"a\":1}", "truncated header", ""},
      {"header length 2^63", u64_le(1ull << 63) + "{}", "exceeds the 100 MB limit", ""},
      {"header length just over 100 MB", u64_le(kMaxHeaderBytes + 1) + "{}", "100 MB", ""},
      {"empty header", make_file(""), "does not start with '{'", ""},
      {"header is an array", make_file("[1,2]"), "does not start with '{'", ""},
      {"header not JSON", make_file("{this is not json}"), "not valid JSON", ""},
      {"header cut mid-object", make_file(R"({"a":{"dtype":"F32")"), "not valid JSON", ""},
      {"offsets past end",
       make_file(R"({"w":{"dtype":"U8","shape":[16],"data_offsets":[0,16]}})", eight),
       "past the end of the data buffer", "w"},
      {"overlapping spans",
       make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                 R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
                 std::string(12, '\0')),
       "overlap", "b"},
      {"duplicate names", make_file(R"({"a":)" + f32x2 + R"(,"a":)" + f32x2 + "}", eight),
       "duplicate tensor name", "a"},
      {"duplicate key in an entry",
       make_file(R"({"w":{"dtype":"F32","dtype":"U8","shape":[2],"data_offsets":[0,8]}})", eight),
       "duplicate key 'dtype'", "w"},
      {"shape/size mismatch",
       make_file(R"({"w":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", eight),
       "does not match", "w"},
      {"shape overflows 64 bits",
       make_file(R"({"w":{"dtype":"F32","shape":[4611686018427387904,4],"data_offsets":[0,8]}})",
                 eight),
       "overflows", "w"},
      {"zero-size shape whose partial product overflows int64",
       make_file(R"({"w":{"dtype":"U8","shape":[4611686018427387904,2,0],"data_offsets":[0,0]}})"),
       "overflows", "w"},
      {"unknown dtype",
       make_file(R"({"w":{"dtype":"F8","shape":[8],"data_offsets":[0,8]}})", eight),
       "unknown dtype 'F8'", "w"},
      {"dtype not a string",
       make_file(R"({"w":{"dtype":4,"shape":[2],"data_offsets":[0,8]}})", eight),
       "dtype must be a string", "w"},
      {"negative dimension",
       make_file(R"({"w":{"dtype":"F32","shape":[-2],"data_offsets":[0,8]}})", eight),
       "non-negative integers", "w"},
      {"fractional dimension",
       make_file(R"({"w":{"dtype":"F32","shape":[2.0],"data_offsets":[0,8]}})", eight),
       "non-negative integers", "w"},
      {"dimension beyond int64",
       make_file(R"({"w":{"dtype":"U8","shape":[9223372036854775808],"data_offsets":[0,8]}})",
                 eight),
       "non-negative integers", "w"},
      {"begin after end",
       make_file(R"({"w":{"dtype":"F32","shape":[0],"data_offsets":[8,0]}})", eight),
       "is after end", "w"},
      {"three offsets",
       make_file(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8,8]}})", eight),
       "data_offsets must be [begin, end]", "w"},
      {"missing key", make_file(R"({"w":{"dtype":"F32","data_offsets":[0,8]}})", eight),
       "missing key 'shape'", "w"},
      {"extra key",
       make_file(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8],"extra":1}})", eight),
       "unexpected key 'extra'", "w"},
      {"entry not an object", make_file(R"({"w":[1,2]})"), "entry must be an object", "w"},
      {"nesting too deep",
       make_file(R"({"w":{"dtype":"F32","shape":[[2]],"data_offsets":[0,8]}})", eight),
       "nests deeper", "w"},
      {"trailing bytes", make_file(R"({"a":)" + f32x2 + "}", eight + "xyz"), "trailing bytes", "a"},
      {"gap between tensors",
       make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                 R"("b":{"dtype":"F32","shape":[2],"data_offsets":[12,20]}})",
                 std::string(20, '\0')),
       "gap in the data buffer", "b"},
      {"gap at the start",
       make_file(R"({"a":{"dtype":"U8","shape":[4],"data_offsets":[4,8]}})", eight),
       "gap in the data buffer", "a"},
      {"__metadata__ value not a string",
       make_file(R"({"__metadata__":{"epoch":3},"a":)" + f32x2 + "}", eight),
       "__metadata__ value for key 'epoch' is not a string", ""},
      {"__metadata__ not an object", make_file(R"({"__metadata__":"pt"})"),
       "__metadata__ must be an object", ""},
  };
}

TEST(SafetensorsReader, RejectsEveryMalformedFileWithItsRule) {
  for (const Malformed& m : malformed_corpus()) {
    SCOPED_TRACE(m.label);
    try {
      File::parse(as_bytes(m.bytes), "corpus.safetensors");
      ADD_FAILURE() << "accepted a malformed file: " << m.label;
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(e.category(), ErrorCategory::kBadFile) << message;
      EXPECT_NE(message.find("'corpus.safetensors'"), std::string::npos) << message;
      EXPECT_NE(message.find(m.rule), std::string::npos)
          << "want '" << m.rule << "' in: " << message;
      if (!m.tensor.empty()) {
        EXPECT_NE(message.find("'" + m.tensor + "'"), std::string::npos)
            << "want tensor '" << m.tensor << "' in: " << message;
      }
    }
  }
}

TEST(SafetensorsReader, ErrorsFromOpenNameThePath) {
  const fs::path path = tmp_path("overlap.safetensors");
  write_file_atomic(path, make_file(R"({"a":{"dtype":"U8","shape":[4],"data_offsets":[0,4]},)"
                                    R"("b":{"dtype":"U8","shape":[4],"data_offsets":[2,6]}})",
                                    std::string(6, 'x')));
  try {
    File::open(path);
    FAIL() << "accepted overlapping spans";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile);
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos) << e.what();
  }
}

TEST(SafetensorsReader, MissingFileIsAnIoError) {
  try {
    File::open(tmp_path("does_not_exist.safetensors"));
    FAIL() << "opened a missing file";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kIo);
  }
}

TEST(SafetensorsReader, MissingTensorNamesItAndTheFile) {
  const auto data = pattern(Dtype::kU8, 2, 0);
  const std::vector<TensorData> tensors = {{"present", Dtype::kU8, {2}, data}};
  const std::string bytes = serialize(tensors);
  const File file = File::parse(as_bytes(bytes), "model.safetensors");
  EXPECT_TRUE(file.contains("present"));
  EXPECT_FALSE(file.contains("absent"));
  try {
    file.tensor("absent");
    FAIL() << "found a tensor that is not there";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile);
    const std::string message = e.what();
    EXPECT_NE(message.find("'absent'"), std::string::npos) << message;
    EXPECT_NE(message.find("'present'"), std::string::npos) << message;
    EXPECT_NE(message.find("model.safetensors"), std::string::npos) << message;
  }
}

TEST(SafetensorsReader, AcceptsUnpaddedHeadersAndZeroSizeTensorsAnywhere) {
  // Other writers need not pad or sort; an empty tensor may sit at any offset inside the buffer.
  const std::string file = make_file(R"({"b":{"dtype":"I16","shape":[2],"data_offsets":[4,8]},)"
                                     R"("a":{"dtype":"U8","shape":[4],"data_offsets":[0,4]},)"
                                     R"("z":{"dtype":"F32","shape":[0,3],"data_offsets":[4,4]}})",
                                     "abcdefgh");
  const File parsed = File::parse(as_bytes(file));
  EXPECT_EQ(parsed.tensors().size(), 3u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(parsed.tensor("b").bytes.data()), 4), "efgh");
  EXPECT_EQ(parsed.tensor("z").numel(), 0);
}

}  // namespace
}  // namespace vla::safetensors
