#include "vla/text/gzip.h"

#include <zlib.h>

#include "vla/core/error.h"

namespace vla::text {

bool is_gzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1F &&
         static_cast<unsigned char>(bytes[1]) == 0x8B;
}

std::string gunzip(std::string_view bytes, std::string_view what) {
  z_stream stream{};
  // 15 + 32: the largest window, and detect a gzip or zlib header automatically.
  if (inflateInit2(&stream, 15 + 32) != Z_OK)
    throw_bad_file(std::string(what) + ": zlib init failed");
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  std::string out;
  char buffer[1 << 16];
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    stream.next_out = reinterpret_cast<Bytef*>(buffer);
    stream.avail_out = sizeof(buffer);
    rc = inflate(&stream, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      const std::string message = stream.msg ? stream.msg : "truncated or corrupt data";
      inflateEnd(&stream);
      throw_bad_file(std::string(what) + ": gzip data is corrupt (" + message + ")");
    }
    out.append(buffer, sizeof(buffer) - stream.avail_out);
  }
  inflateEnd(&stream);
  return out;
}

}  // namespace vla::text
