// Codecs of the server: base64, msgpack_numpy (openpi's ndarray encoding), uploaded images and
// JSON bodies. The msgpack test data is packed here with msgpack-c++ directly, the way openpi's
// Python encoder lays it out, not with the server's own writer.
#include <gtest/gtest.h>

#include <cstring>
#include <msgpack.hpp>

#include "openpi_pack.h"
#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/serve/base64.h"
#include "vla/serve/image_upload.h"
#include "vla/serve/json_body.h"
#include "vla/serve/msgpack_numpy.h"

namespace vla::serve {
namespace {

using testing::bin;
using testing::Packer;

// {b"__ndarray__": True, b"data": ..., b"dtype": "<f4", b"shape": (..)} as openpi packs it.
msgpack::object_handle openpi_array(const std::string& dtype, std::vector<int> shape,
                                    const std::string& data) {
  msgpack::sbuffer buf;
  Packer pk(buf);
  testing::pack_ndarray(pk, dtype, shape, data);
  return msgpack::unpack(buf.data(), buf.size());
}

std::string floats(std::vector<float> v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
}

TEST(Base64, RoundTripsEveryLengthMod3) {
  for (const std::string& s :
       std::vector<std::string>{"", "a", "ab", "abc", "abcd", std::string("\0\xff\x10", 3)}) {
    EXPECT_EQ(base64_decode(base64_encode(s)), s);
  }
  EXPECT_EQ(base64_encode("hello"), "aGVsbG8=");
  EXPECT_EQ(base64_decode("aGVs\nbG8"), "hello");  // wrapped, unpadded
  EXPECT_EQ(base64_decode("data:image/png;base64,aGVsbG8="), "hello");
}

TEST(Base64, RefusesOtherAlphabetsAndBadPadding) {
  EXPECT_THROW(base64_decode("aGV*bG8="), Error);
  EXPECT_THROW(base64_decode("aGVsbG8=x"), Error);
  EXPECT_THROW(base64_decode("a"), Error);
  EXPECT_THROW(base64_decode("data:image/png,raw"), Error);
}

TEST(MsgpackNumpy, DecodesOpenpiFloatArray) {
  auto h = openpi_array("<f4", {2, 3}, floats({1, 2, 3, 4, 5, 6}));
  ASSERT_TRUE(is_ndarray(h.get()));
  const NdArray a = ndarray_from_msgpack(h.get(), "x");
  EXPECT_EQ(a.dtype, "<f4");
  EXPECT_EQ(a.shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(ndarray_to_doubles(a, "x"), (std::vector<double>{1, 2, 3, 4, 5, 6}));
}

TEST(MsgpackNumpy, RefusesSizeMismatchBigEndianAndObjectDtypes) {
  EXPECT_THROW(ndarray_from_msgpack(openpi_array("<f4", {2, 3}, floats({1, 2})).get(), "x"), Error);
  EXPECT_THROW(ndarray_from_msgpack(openpi_array(">f4", {1}, floats({1})).get(), "x"), Error);
  EXPECT_THROW(ndarray_from_msgpack(openpi_array("|O", {1}, "abcdefgh").get(), "x"), Error);
  EXPECT_THROW(ndarray_from_msgpack(openpi_array("<c8", {1}, "abcdefgh").get(), "x"), Error);
  try {
    ndarray_from_msgpack(openpi_array("<f4", {2, 3}, floats({1, 2})).get(), "observation/state");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("observation/state"), std::string::npos);
  }
}

TEST(MsgpackNumpy, ImagesFromUint8HwcChwAndFloat) {
  std::string hwc(2 * 5 * 3, 0);
  for (std::size_t i = 0; i < hwc.size(); ++i) hwc[i] = static_cast<char>(i * 5);
  const Image a =
      ndarray_to_image(ndarray_from_msgpack(openpi_array("|u1", {2, 5, 3}, hwc).get(), "i"), "i");
  EXPECT_EQ(a.width, 5);
  EXPECT_EQ(a.height, 2);
  EXPECT_EQ(a.at(1, 0, 2), 25);  // (y 0, x 1, c 2) → index 5

  // CHW of the same picture gives the same pixels (a last dimension of 1, 3 or 4 means HWC).
  std::string chw(hwc.size(), 0);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 5; ++x) chw[(c * 2 + y) * 5 + x] = hwc[(y * 5 + x) * 3 + c];
  EXPECT_EQ(
      ndarray_to_image(ndarray_from_msgpack(openpi_array("|u1", {3, 2, 5}, chw).get(), "i"), "i"),
      a);

  const Image f = ndarray_to_image(
      ndarray_from_msgpack(openpi_array("<f4", {1, 1, 3}, floats({0.0f, 1.0f, 0.5f})).get(), "i"),
      "i");
  EXPECT_EQ(f.at(0, 0, 1), 255);
  EXPECT_EQ(f.at(0, 0, 2), 128);
  EXPECT_THROW(
      ndarray_to_image(ndarray_from_msgpack(openpi_array("|u1", {2, 2, 2}, "12345678").get(), "i"),
                       "i"),
      Error);
  EXPECT_THROW(ndarray_to_image(
                   ndarray_from_msgpack(openpi_array("<i4", {1, 1, 1}, "1234").get(), "i"), "i"),
               Error);
}

TEST(MsgpackNumpy, ScalarsIncludingNpGeneric) {
  msgpack::sbuffer buf;
  Packer pk(buf);
  pk.pack_map(3);
  bin(pk, "__npgeneric__");
  pk.pack(true);
  bin(pk, "data");
  pk.pack(42);
  bin(pk, "dtype");
  pk.pack(std::string("<i8"));
  auto h = msgpack::unpack(buf.data(), buf.size());
  EXPECT_EQ(scalar_from_msgpack(h.get()), 42.0);
  EXPECT_EQ(scalar_from_msgpack(msgpack::object(7)), 7.0);
  EXPECT_FALSE(scalar_from_msgpack(msgpack::object()).has_value());
}

TEST(MsgpackNumpy, WriterUsesOpenpiBinKeys) {
  msgpack::sbuffer buf;
  Packer pk(buf);
  pack_ndarray(pk, float32_matrix({{1, 2}, {3, 4}, {5, 6}}));
  auto h = msgpack::unpack(buf.data(), buf.size());
  const msgpack::object& o = h.get();
  ASSERT_EQ(o.type, msgpack::type::MAP);
  for (std::uint32_t i = 0; i < o.via.map.size; ++i) {
    EXPECT_EQ(o.via.map.ptr[i].key.type, msgpack::type::BIN);  // openpi looks up b"__ndarray__"
  }
  const NdArray a = ndarray_from_msgpack(o, "actions");
  EXPECT_EQ(a.shape, (std::vector<std::int64_t>{3, 2}));
  float v[6];
  std::memcpy(v, a.data.data(), sizeof v);
  EXPECT_EQ(v[5], 6.0f);
}

TEST(ImageUpload, DecodesPngAndJpegToRgb) {
  Image rgba(20, 10, 4);
  rgba.at(3, 2, 0) = 200;
  const Image png = decode_uploaded_image(encode_png(rgba), "images.front");
  EXPECT_EQ(png.channels, 3);
  EXPECT_EQ(png.at(3, 2, 0), 200);
  Image rgb(24, 16, 3);
  const Image jpeg = decode_uploaded_image(encode_jpeg(rgb), "images.front");
  EXPECT_EQ(jpeg.width, 24);
  EXPECT_EQ(jpeg.channels, 3);
}

TEST(ImageUpload, RefusesGarbageCorruptAndHugeHeaders) {
  EXPECT_THROW(decode_uploaded_image("GIF89a....", "images.front"), Error);
  std::string png = encode_png(Image(8, 8, 3));
  EXPECT_THROW(decode_uploaded_image(png.substr(0, png.size() / 2), "images.front"), Error);
  // A valid PNG header that claims 50000 × 50000 is refused before decoding.
  std::string bomb = png;
  const unsigned char big[4] = {0x00, 0x00, 0xC3, 0x50};  // 50000
  std::memcpy(bomb.data() + 16, big, 4);
  std::memcpy(bomb.data() + 20, big, 4);
  try {
    decode_uploaded_image(bomb, "images.front");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("50000x50000"), std::string::npos) << e.what();
  }
}

TEST(JsonBody, NamesUnknownFieldsInvalidUtf8AndTypes) {
  EXPECT_EQ(parse_json_object(R"({"instruction": "go"})", {"instruction"})["instruction"], "go");
  EXPECT_TRUE(parse_json_object("", {}, /*empty_ok=*/true).empty());
  try {
    parse_json_object(R"({"instuction": "go"})", {"instruction"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown field 'instuction'"), std::string::npos);
  }
  try {
    parse_json_object("{\"instruction\": \"go \xff\xfe\"}", {"instruction"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("UTF-8"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_json_object("[1, 2]", {}), Error);
  EXPECT_THROW(parse_json_object("{\"a\": ", {"a"}), Error);
  const auto j = parse_json_object(R"({"seed": -1, "target": 3})", {"seed", "target"});
  EXPECT_THROW(uint_field(j, "seed", 0), Error);
  EXPECT_THROW(string_field(j, "target"), Error);
}

}  // namespace
}  // namespace vla::serve
