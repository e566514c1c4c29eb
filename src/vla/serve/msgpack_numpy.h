// NumPy arrays in msgpack, encoded the way openpi's `msgpack_numpy` does, so that openpi robot
// clients talk to libvla unchanged:
//   ndarray → map { b"__ndarray__": true, b"data": bin (C-order bytes), b"dtype": str ("<f4"),
//                   b"shape": array of ints }
//   numpy scalar → map { b"__npgeneric__": true, b"data": the native value, b"dtype": str }
// The keys are msgpack *bin* (Python bytes), which is what openpi's decoder looks up; the decoder
// here accepts bin or str keys. Only little-endian (or byte-order-free "|") bool, int, uint and
// float dtypes are supported; anything else is refused with a message naming the field.
//
// Contract: decoding never trusts the sender — the byte count must equal prod(shape) × itemsize,
// shapes are non-negative and bounded, and failures throw vla::Error (invalid argument or
// unsupported) naming `what`.
#pragma once

#include <cstdint>
#include <msgpack.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vla/core/image.h"

namespace vla::serve {

struct NdArray {
  std::string dtype;                // numpy dtype.str: "<f4", "|u1", "<i8", ...
  std::vector<std::int64_t> shape;  // C order
  std::string data;                 // prod(shape) * itemsize bytes

  std::int64_t element_count() const;
};

// Item size in bytes of a supported dtype; throws vla::Error (unsupported) otherwise.
int dtype_item_size(std::string_view dtype, std::string_view what);

// A msgpack string or bin as bytes; nullopt for other types.
std::optional<std::string_view> as_bytes(const msgpack::object& o);
// Looks up `key` (bin or str) in a msgpack map; nullptr when absent or `map` is not a map.
const msgpack::object* map_find(const msgpack::object& map, std::string_view key);

bool is_ndarray(const msgpack::object& o);
bool is_npgeneric(const msgpack::object& o);
NdArray ndarray_from_msgpack(const msgpack::object& o, std::string_view what);
// A number: msgpack int/float, bool, or an __npgeneric__ scalar; nullopt otherwise.
std::optional<double> scalar_from_msgpack(const msgpack::object& o);

// Every element as double, in C order (state vectors).
std::vector<double> ndarray_to_doubles(const NdArray& a, std::string_view what);
// An image from uint8 (0..255) or float (0..1) data, HWC or CHW with 1, 3 or 4 channels, or a
// [H, W] gray image; returned as RGB HWC uint8.
Image ndarray_to_image(const NdArray& a, std::string_view what);

// Writers (openpi layout, bin keys).
void pack_ndarray(msgpack::packer<msgpack::sbuffer>& pk, const NdArray& a);
NdArray float32_matrix(const std::vector<std::vector<float>>& rows);  // [rows, cols] "<f4"

}  // namespace vla::serve
