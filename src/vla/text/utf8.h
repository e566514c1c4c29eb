// UTF-8 scanning shared by the tokenizers: where the valid runs of a byte string are, how long
// one character is, which code points are white space.
//
// Tokenizer input is a byte string that is usually, but not always, valid UTF-8. The tokenizers
// never reject it: valid runs go through normalization and pre-tokenization, invalid bytes are
// kept as they are (see docs/tokenizers.md, "Invalid UTF-8").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vla::text {

// Length in bytes of the well-formed UTF-8 character starting at text[pos], or 0 when the bytes
// there are not one (bad lead byte, truncated, overlong, surrogate, > U+10FFFF).
std::size_t utf8_char_length(std::string_view text, std::size_t pos);

// Decodes the well-formed character at text[pos] (its length is utf8_char_length(text, pos)).
char32_t utf8_decode_at(std::string_view text, std::size_t pos);

// Appends the UTF-8 encoding of a valid code point.
void utf8_append(std::string& out, char32_t code_point);

bool is_valid_utf8(std::string_view text);

// A maximal run of either well-formed UTF-8 or of bytes that are not.
struct Utf8Run {
  std::string_view bytes;
  bool valid;
};
// Splits `text` into alternating valid and invalid runs, in order; empty text gives none.
std::vector<Utf8Run> split_utf8_runs(std::string_view text);

// Replaces every ill-formed sequence by U+FFFD (one per maximal invalid subpart, as the Unicode
// standard recommends), for callers that need displayable text from decode().
std::string to_valid_utf8(std::string_view text);

// Unicode White_Space property (the same set as Rust's char::is_whitespace).
bool is_unicode_whitespace(char32_t code_point);

}  // namespace vla::text
