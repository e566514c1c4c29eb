// The GPT-2 byte-level alphabet: each of the 256 byte values is spelled by one printable Unicode
// character, so that a vocabulary of strings can hold arbitrary bytes (space is "Ġ", newline
// "Ċ"). Byte-level BPE vocabularies (GPT-2, Qwen, SmolLM2) store their tokens in this alphabet.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace vla::text {

// The UTF-8 spelling of byte `b` in the byte-level alphabet.
std::string_view byte_level_char(unsigned char b);

// Maps every byte of `bytes` to its byte-level character.
std::string bytes_to_byte_level(std::string_view bytes);

// The inverse: a byte-level string back to raw bytes; nullopt when a character of `text` is not
// in the alphabet (such strings are passed through verbatim by the ByteLevel decoder).
std::optional<std::string> byte_level_to_bytes(std::string_view text);

}  // namespace vla::text
