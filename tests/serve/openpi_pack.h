// Client-side msgpack packing the way openpi's Python `msgpack_numpy` lays messages out, for the
// suites' hand-made requests: byte-string keys and numpy arrays as
// {b"__ndarray__": True, b"data": arr.tobytes(), b"dtype": arr.dtype.str, b"shape": arr.shape}.
// Written with msgpack-c++ directly, never with the server's own writer.
#pragma once

#include <msgpack.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace vla::serve::testing {

using Packer = msgpack::packer<msgpack::sbuffer>;

// A Python bytes object (msgpack bin).
inline void bin(Packer& pk, std::string_view s) {
  pk.pack_bin(static_cast<std::uint32_t>(s.size()));
  pk.pack_bin_body(s.data(), static_cast<std::uint32_t>(s.size()));
}

inline void pack_ndarray(Packer& pk, const std::string& dtype, const std::vector<int>& shape,
                         std::string_view data) {
  pk.pack_map(4);
  bin(pk, "__ndarray__");
  pk.pack(true);
  bin(pk, "data");
  bin(pk, data);
  bin(pk, "dtype");
  pk.pack(dtype);
  bin(pk, "shape");
  pk.pack(shape);
}

}  // namespace vla::serve::testing
