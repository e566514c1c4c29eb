#include "vla/serve/msgpack_numpy.h"

#include <cmath>
#include <cstring>

#include "vla/core/error.h"
#include "vla/core/image.h"

namespace vla::serve {

namespace {

constexpr std::int64_t kMaxElements = std::int64_t{1} << 31;  // 2^31 (sane upper bound)

std::string field(std::string_view what) {
  return std::string(what);
}

void pack_bin_key(msgpack::packer<msgpack::sbuffer>& pk, std::string_view key) {
  pk.pack_bin(static_cast<std::uint32_t>(key.size()));
  pk.pack_bin_body(key.data(), static_cast<std::uint32_t>(key.size()));
}

template <class T>
T load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// Element i of a supported dtype as double.
double element(const NdArray& a, std::size_t i) {
  const char kind = a.dtype[1];
  const int size = a.dtype[2] - '0';
  const char* p = a.data.data() + i * static_cast<std::size_t>(size);
  switch (kind) {
    case 'b':
      return *p != 0 ? 1.0 : 0.0;
    case 'u':
      switch (size) {
        case 1:
          return load<std::uint8_t>(p);
        case 2:
          return load<std::uint16_t>(p);
        case 4:
          return load<std::uint32_t>(p);
        default:
          return static_cast<double>(load<std::uint64_t>(p));
      }
    case 'i':
      switch (size) {
        case 1:
          return load<std::int8_t>(p);
        case 2:
          return load<std::int16_t>(p);
        case 4:
          return load<std::int32_t>(p);
        default:
          return static_cast<double>(load<std::int64_t>(p));
      }
    default:
      return size == 4 ? load<float>(p) : load<double>(p);
  }
}

}  // namespace

std::int64_t NdArray::element_count() const {
  std::int64_t n = 1;
  for (std::int64_t d : shape) n *= d;
  return n;
}

int dtype_item_size(std::string_view dtype, std::string_view what) {
  const auto unsupported = [&] {
    throw Error(ErrorCategory::kUnsupported,
                field(what) + ": dtype '" + std::string(dtype) +
                    "' is not supported (use little-endian bool, int, uint or float: '|u1', "
                    "'<f4', '<f8', '<i8', ...)");
  };
  if (dtype.size() != 3) unsupported();
  const char order = dtype[0], kind = dtype[1], size = dtype[2];
  if (order != '<' && order != '|') unsupported();
  switch (kind) {
    case 'b':
      if (size != '1') unsupported();
      return 1;
    case 'u':
    case 'i':
      if (size != '1' && size != '2' && size != '4' && size != '8') unsupported();
      if (order == '|' && size != '1') unsupported();
      return size - '0';
    case 'f':
      if (size != '4' && size != '8') unsupported();
      return size - '0';
    default:
      unsupported();
  }
  return 0;
}

std::optional<std::string_view> as_bytes(const msgpack::object& o) {
  if (o.type == msgpack::type::STR) return std::string_view(o.via.str.ptr, o.via.str.size);
  if (o.type == msgpack::type::BIN) return std::string_view(o.via.bin.ptr, o.via.bin.size);
  return std::nullopt;
}

const msgpack::object* map_find(const msgpack::object& map, std::string_view key) {
  if (map.type != msgpack::type::MAP) return nullptr;
  for (std::uint32_t i = 0; i < map.via.map.size; ++i) {
    const auto k = as_bytes(map.via.map.ptr[i].key);
    if (k && *k == key) return &map.via.map.ptr[i].val;
  }
  return nullptr;
}

namespace {
bool flag_set(const msgpack::object& o, std::string_view key) {
  const msgpack::object* v = map_find(o, key);
  return v != nullptr && v->type == msgpack::type::BOOLEAN && v->via.boolean;
}
}  // namespace

bool is_ndarray(const msgpack::object& o) {
  return flag_set(o, "__ndarray__");
}
bool is_npgeneric(const msgpack::object& o) {
  return flag_set(o, "__npgeneric__");
}

NdArray ndarray_from_msgpack(const msgpack::object& o, std::string_view what) {
  if (!is_ndarray(o)) {
    throw_invalid_argument(field(what) +
                           ": expected a numpy array (msgpack_numpy map with __ndarray__)");
  }
  const msgpack::object* data = map_find(o, "data");
  const msgpack::object* dtype = map_find(o, "dtype");
  const msgpack::object* shape = map_find(o, "shape");
  if (!data || !dtype || !shape) {
    throw_invalid_argument(field(what) + ": numpy array needs 'data', 'dtype' and 'shape'");
  }
  const auto bytes = as_bytes(*data);
  const auto dtype_text = as_bytes(*dtype);
  if (!bytes) throw_invalid_argument(field(what) + ": numpy 'data' must be bytes");
  if (!dtype_text) throw_invalid_argument(field(what) + ": numpy 'dtype' must be a string");
  if (shape->type != msgpack::type::ARRAY || shape->via.array.size > 8) {
    throw_invalid_argument(field(what) + ": numpy 'shape' must be an array of at most 8 ints");
  }
  NdArray a;
  a.dtype = std::string(*dtype_text);
  const int item = dtype_item_size(a.dtype, what);
  std::int64_t count = 1;
  for (std::uint32_t i = 0; i < shape->via.array.size; ++i) {
    const msgpack::object& d = shape->via.array.ptr[i];
    if (d.type != msgpack::type::POSITIVE_INTEGER ||
        d.via.u64 > static_cast<std::uint64_t>(kMaxElements)) {
      throw_invalid_argument(field(what) + ": numpy 'shape' entries must be non-negative ints");
    }
    a.shape.push_back(static_cast<std::int64_t>(d.via.u64));
    count *= a.shape.back();
    if (count > kMaxElements) throw_invalid_argument(field(what) + ": array is too large");
  }
  if (static_cast<std::uint64_t>(count) * static_cast<std::uint64_t>(item) != bytes->size()) {
    throw_invalid_argument(field(what) + ": numpy 'data' has " + std::to_string(bytes->size()) +
                           " bytes but shape × itemsize needs " + std::to_string(count * item));
  }
  a.data = std::string(*bytes);
  return a;
}

std::optional<double> scalar_from_msgpack(const msgpack::object& o) {
  switch (o.type) {
    case msgpack::type::POSITIVE_INTEGER:
      return static_cast<double>(o.via.u64);
    case msgpack::type::NEGATIVE_INTEGER:
      return static_cast<double>(o.via.i64);
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      return o.via.f64;
    case msgpack::type::BOOLEAN:
      return o.via.boolean ? 1.0 : 0.0;
    case msgpack::type::MAP:
      if (is_npgeneric(o)) {
        if (const msgpack::object* d = map_find(o, "data"); d && d->type != msgpack::type::MAP) {
          return scalar_from_msgpack(*d);
        }
      }
      // A 0-d or one-element ndarray is a scalar too (np.asarray(3)).
      if (is_ndarray(o)) {
        const NdArray a = ndarray_from_msgpack(o, "scalar");
        if (a.element_count() == 1) return element(a, 0);
      }
      return std::nullopt;
    default:
      return std::nullopt;
  }
}

std::vector<double> ndarray_to_doubles(const NdArray& a, std::string_view what) {
  const std::int64_t n = a.element_count();
  std::vector<double> out(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    out[static_cast<std::size_t>(i)] = element(a, static_cast<std::size_t>(i));
    if (!std::isfinite(out[static_cast<std::size_t>(i)])) {
      throw_invalid_argument(field(what) + ": element " + std::to_string(i) + " is not finite");
    }
  }
  return out;
}

Image ndarray_to_image(const NdArray& a, std::string_view what) {
  const auto channels_ok = [](std::int64_t c) { return c == 1 || c == 3 || c == 4; };
  std::int64_t h = 0, w = 0, c = 0;
  bool chw = false;
  if (a.shape.size() == 2) {
    h = a.shape[0], w = a.shape[1], c = 1;
  } else if (a.shape.size() == 3 && channels_ok(a.shape[2])) {
    h = a.shape[0], w = a.shape[1], c = a.shape[2];
  } else if (a.shape.size() == 3 && channels_ok(a.shape[0])) {
    c = a.shape[0], h = a.shape[1], w = a.shape[2], chw = true;
  } else {
    throw_invalid_argument(field(what) +
                           ": image shape must be [H, W, C] or [C, H, W] with C in {1, 3, 4}, "
                           "or [H, W]");
  }
  if (h <= 0 || w <= 0 || h > 4096 || w > 4096) {
    throw_invalid_argument(field(what) + ": image must be 1..4096 pixels on each side");
  }
  const bool is_u8 = a.dtype == "|u1" || a.dtype == "<u1";
  const bool is_float = a.dtype[1] == 'f';
  if (!is_u8 && !is_float) {
    throw Error(ErrorCategory::kUnsupported,
                field(what) +
                    ": image dtype must be uint8 ('|u1', 0..255) or float ('<f4', "
                    "0..1), got '" +
                    a.dtype + "'");
  }
  Image image(static_cast<int>(w), static_cast<int>(h), static_cast<int>(c));
  for (std::int64_t y = 0; y < h; ++y) {
    for (std::int64_t x = 0; x < w; ++x) {
      for (std::int64_t k = 0; k < c; ++k) {
        const std::size_t src =
            static_cast<std::size_t>(chw ? (k * h + y) * w + x : (y * w + x) * c + k);
        double v = element(a, src);
        if (is_float) {
          if (!std::isfinite(v)) throw_invalid_argument(field(what) + ": image has NaN or Inf");
          v = std::round(std::clamp(v, 0.0, 1.0) * 255.0);
        }
        image.at(static_cast<int>(x), static_cast<int>(y), static_cast<int>(k)) =
            static_cast<std::uint8_t>(v);
      }
    }
  }
  return to_rgb(std::move(image));
}

void pack_ndarray(msgpack::packer<msgpack::sbuffer>& pk, const NdArray& a) {
  pk.pack_map(4);
  pack_bin_key(pk, "__ndarray__");
  pk.pack_true();
  pack_bin_key(pk, "data");
  pk.pack_bin(static_cast<std::uint32_t>(a.data.size()));
  pk.pack_bin_body(a.data.data(), static_cast<std::uint32_t>(a.data.size()));
  pack_bin_key(pk, "dtype");
  pk.pack(a.dtype);
  pack_bin_key(pk, "shape");
  pk.pack_array(static_cast<std::uint32_t>(a.shape.size()));
  for (std::int64_t d : a.shape) pk.pack(d);
}

NdArray float32_matrix(const std::vector<std::vector<float>>& rows) {
  NdArray a;
  a.dtype = "<f4";
  const std::size_t cols = rows.empty() ? 0 : rows.front().size();
  a.shape = {static_cast<std::int64_t>(rows.size()), static_cast<std::int64_t>(cols)};
  a.data.resize(rows.size() * cols * sizeof(float));
  char* out = a.data.data();
  for (const auto& row : rows) {
    if (row.size() != cols) {
      throw Error(ErrorCategory::kInternal, "float32_matrix: ragged rows");
    }
    std::memcpy(out, row.data(), cols * sizeof(float));
    out += cols * sizeof(float);
  }
  return a;
}

}  // namespace vla::serve
