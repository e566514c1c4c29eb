#include "vla/text/byte_level.h"

#include <array>

#include "vla/text/utf8.h"

namespace vla::text {
namespace {

struct ByteLevelTables {
  std::array<std::string, 256> spelling;
  std::array<int, 324> byte_of_code_point;  // the alphabet lies in U+0021..U+0143; -1 elsewhere

  ByteLevelTables() {
    byte_of_code_point.fill(-1);
    // Printable Latin-1 bytes spell themselves; the rest take code points from U+0100 upwards.
    char32_t next = 256;
    for (int b = 0; b < 256; ++b) {
      const bool printable = (b >= 0x21 && b <= 0x7E) || (b >= 0xA1 && b <= 0xAC) || b >= 0xAE;
      const char32_t cp = printable ? static_cast<char32_t>(b) : next++;
      utf8_append(spelling[b], cp);
      byte_of_code_point[cp] = b;
    }
  }
};

const ByteLevelTables& tables() {
  static const ByteLevelTables t;
  return t;
}

}  // namespace

std::string_view byte_level_char(unsigned char b) {
  return tables().spelling[b];
}

std::string bytes_to_byte_level(std::string_view bytes) {
  const auto& t = tables();
  std::string out;
  out.reserve(bytes.size() * 2);
  for (char c : bytes) out.append(t.spelling[static_cast<unsigned char>(c)]);
  return out;
}

std::optional<std::string> byte_level_to_bytes(std::string_view text) {
  const auto& t = tables();
  std::string out;
  out.reserve(text.size());
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t n = utf8_char_length(text, pos);
    if (n == 0) return std::nullopt;
    const char32_t cp = utf8_decode_at(text, pos);
    if (cp >= t.byte_of_code_point.size() || t.byte_of_code_point[cp] < 0) return std::nullopt;
    out.push_back(static_cast<char>(t.byte_of_code_point[cp]));
    pos += n;
  }
  return out;
}

}  // namespace vla::text
