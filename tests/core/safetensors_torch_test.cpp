#include "vla/core/safetensors_torch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>

#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::safetensors {
namespace {

namespace fs = std::filesystem;

fs::path tmp_path(const std::string& name) {
  const fs::path dir = fs::path(VLA_TEST_TMP_DIR) / "safetensors_torch";
  fs::create_directories(dir);
  return dir / name;
}

std::string u64_le(std::uint64_t value) {
  std::string out;
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
  return out;
}

// Same bytes, dtype and shape: bit-exact, so NaN payloads and -0.0 count too.
void expect_bit_identical(const torch::Tensor& actual, const torch::Tensor& expected,
                          const std::string& what) {
  ASSERT_EQ(actual.scalar_type(), expected.scalar_type()) << what;
  ASSERT_EQ(actual.sizes(), expected.sizes()) << what;
  ASSERT_TRUE(actual.is_contiguous()) << what;
  const torch::Tensor e = expected.contiguous();
  ASSERT_EQ(actual.nbytes(), e.nbytes()) << what;
  EXPECT_EQ(std::memcmp(actual.data_ptr(), e.data_ptr(), e.nbytes()), 0) << what;
}

bool inside(const void* pointer, std::span<const std::byte> region) {
  const auto* p = static_cast<const std::byte*>(pointer);
  return p >= region.data() && p < region.data() + region.size();
}

// One tensor per dtype, with the values that break careless conversions.
NamedTensors every_dtype() {
  torch::manual_seed(7);
  const auto special = [](torch::Dtype dtype) {
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return torch::tensor({0.0, -0.0, inf, -inf, nan, 1e-30, 65504.0, -1.5}, torch::kFloat64)
        .to(dtype)
        .reshape({2, 4});
  };
  NamedTensors tensors;
  for (const Dtype dtype : kAllDtypes) {
    const torch::Dtype t = to_torch_dtype(dtype);
    const std::string name = "t." + std::string(dtype_name(dtype));
    if (torch::isFloatingType(t)) {
      tensors.emplace_back(name, torch::cat({special(t), torch::randn({3, 4}).to(t)}));
    } else if (t == torch::kBool) {
      tensors.emplace_back(name, torch::randint(0, 2, {5, 3}).to(t));
    } else {
      // Full range of the type, extremes included.
      const auto info_min = t == torch::kUInt8 ? 0.0 : -std::pow(2.0, 8 * dtype_size(dtype) - 1);
      torch::Tensor v = torch::randint(-100, 100, {4, 5}, torch::kInt64).to(t);
      v.view(-1)[0] = torch::full({}, info_min, torch::kFloat64).to(t);
      tensors.emplace_back(name, v);
    }
  }
  tensors.emplace_back("i64.max", torch::tensor({std::numeric_limits<std::int64_t>::max(),
                                                 std::numeric_limits<std::int64_t>::min()}));
  return tensors;
}

TEST(SafetensorsTorch, EveryDtypeRoundTripsBitExact) {
  const NamedTensors tensors = every_dtype();
  const fs::path path = tmp_path("every_dtype.safetensors");
  save(path, tensors, {{"format", "pt"}});
  const auto loaded = load(path);
  ASSERT_EQ(loaded.size(), tensors.size());
  for (const auto& [name, expected] : tensors) {
    ASSERT_EQ(loaded.count(name), 1u) << name;
    expect_bit_identical(loaded.at(name), expected, name);
  }
  EXPECT_EQ(File::open(path).metadata().at("format"), "pt");
}

TEST(SafetensorsTorch, DtypeMappingCoversTheFormat) {
  for (const Dtype dtype : kAllDtypes) EXPECT_EQ(from_torch_dtype(to_torch_dtype(dtype)), dtype);
  try {
    from_torch_dtype(torch::kComplexFloat);
    FAIL() << "complex has no safetensors dtype here";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kUnsupported);
  }
}

TEST(SafetensorsTorch, AlignedTensorsShareTheMappingAndOutliveTheFile) {
  const torch::Tensor weight = torch::arange(12, torch::kFloat32).reshape({3, 4});
  const torch::Tensor ids = torch::arange(5, torch::kInt64);
  const fs::path path = tmp_path("zero_copy.safetensors");
  save(path, {{"weight", weight}, {"ids", ids}});
  const std::string on_disk = read_file(path);

  torch::Tensor loaded_weight;
  std::weak_ptr<const MappedFile> mapping;
  {
    const File file = File::open(path);
    mapping = file.mapping();
    loaded_weight = to_tensor(file, "weight");
    const torch::Tensor loaded_ids = to_tensor(file, "ids");
    EXPECT_TRUE(inside(loaded_weight.data_ptr(), file.mapping()->bytes()));
    EXPECT_TRUE(inside(loaded_ids.data_ptr(), file.mapping()->bytes()));
    EXPECT_EQ(loaded_weight.data_ptr(),
              static_cast<const void*>(file.tensor("weight").bytes.data()));
  }
  // The tensor holds the map alive after the File is gone, and still reads the right values.
  EXPECT_FALSE(mapping.expired());
  EXPECT_TRUE(torch::equal(loaded_weight, weight));

  // Copy-on-write: writing to the loaded tensor leaves the file as it was.
  loaded_weight.fill_(-1.0f);
  EXPECT_EQ(read_file(path), on_disk);
  EXPECT_TRUE(torch::equal(load(path).at("weight"), weight));

  loaded_weight = torch::Tensor();
  EXPECT_TRUE(mapping.expired());
}

TEST(SafetensorsTorch, MisalignedTensorIsCopiedAndCorrect) {
  // A U8 byte first puts the F32 at an odd address; other writers may lay files out so.
  const float values[2] = {1.5f, -2.25f};
  std::string header = R"({"pad":{"dtype":"U8","shape":[1],"data_offsets":[0,1]},)"
                       R"("w":{"dtype":"F32","shape":[2],"data_offsets":[1,9]}})";
  header.append((8 - (8 + header.size()) % 8) % 8, ' ');
  std::string bytes = u64_le(header.size()) + header + "\x07";
  bytes.append(reinterpret_cast<const char*>(values), sizeof(values));
  const fs::path path = tmp_path("misaligned.safetensors");
  write_file_atomic(path, bytes);

  const File file = File::open(path);
  ASSERT_NE(reinterpret_cast<std::uintptr_t>(file.tensor("w").bytes.data()) % 4, 0u);
  const torch::Tensor w = to_tensor(file, "w");
  EXPECT_FALSE(inside(w.data_ptr(), file.mapping()->bytes()));
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(w.data_ptr()) % 4, 0u);
  EXPECT_TRUE(torch::equal(w, torch::tensor({1.5f, -2.25f})));
  EXPECT_EQ(to_tensor(file, "pad").item<std::uint8_t>(), 7);
}

TEST(SafetensorsTorch, ParsedFromMemoryTensorsAreCopies) {
  const torch::Tensor t = torch::arange(6, torch::kInt32);
  const std::string bytes = serialize(NamedTensors{{"t", t}});
  const std::span<const std::byte> view(reinterpret_cast<const std::byte*>(bytes.data()),
                                        bytes.size());
  const torch::Tensor loaded = to_tensor(File::parse(view), "t");
  EXPECT_FALSE(inside(loaded.data_ptr(), view));
  EXPECT_TRUE(torch::equal(loaded, t));
}

TEST(SafetensorsTorch, SavesNonContiguousScalarAndEmptyTensors) {
  const torch::Tensor base = torch::arange(6, torch::kFloat64).reshape({2, 3});
  const NamedTensors tensors = {{"transposed", base.t()},
                                {"scalar", torch::tensor(3.5f)},
                                {"empty", torch::empty({0, 4}, torch::kBFloat16)},
                                {"sliced", base.index({torch::indexing::Slice(), 1})}};
  const fs::path path = tmp_path("layouts.safetensors");
  save(path, tensors);
  const auto loaded = load(path);
  EXPECT_TRUE(torch::equal(loaded.at("transposed"), base.t()));
  EXPECT_EQ(loaded.at("scalar").dim(), 0);
  EXPECT_EQ(loaded.at("scalar").item<float>(), 3.5f);
  EXPECT_EQ(loaded.at("empty").sizes(), (std::vector<std::int64_t>{0, 4}));
  EXPECT_EQ(loaded.at("empty").scalar_type(), torch::kBFloat16);
  EXPECT_TRUE(torch::equal(loaded.at("sliced"), torch::tensor({1.0, 4.0}, torch::kFloat64)));
}

TEST(SafetensorsTorch, BoolBytesOtherThanZeroOrOneAreABadFile) {
  std::string header = R"({"mask":{"dtype":"BOOL","shape":[3],"data_offsets":[0,3]}})";
  const std::string bytes = u64_le(header.size()) + header + std::string("\x01\x00\x02", 3);
  const File file = File::parse({reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()},
                                "mask.safetensors");
  try {
    to_tensor(file, "mask");
    FAIL() << "loaded a BOOL byte of 2";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile);
    EXPECT_NE(std::string(e.what()).find("'mask'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not 0 or 1"), std::string::npos) << e.what();
  }
}

TEST(SafetensorsTorch, UndefinedTensorIsRejected) {
  try {
    serialize(NamedTensors{{"missing", torch::Tensor()}});
    FAIL() << "serialized an undefined tensor";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("'missing'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vla::safetensors
