// Pre-tokenizers of tokenizer.json ("pre_tokenizer": {...}): normalized text -> the "words" that
// the BPE model encodes one at a time. Supported types: Split (String or Regex pattern, every
// delimiter behaviour, invert), ByteLevel (with or without the GPT-2 regex, add_prefix_space),
// Metaspace, Whitespace, WhitespaceSplit, Digits, Punctuation, Sequence. Any other type is a
// kBadFile error naming it. The semantics follow the Hugging Face `tokenizers` library: each
// step refines the pieces the previous step produced; empty pieces are dropped.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/text/json_fields.h"

namespace vla::text {

class PreTokenizer {
 public:
  virtual ~PreTokenizer() = default;
  // Splits every piece further. `first_section` is true for the text before the first added
  // token (Metaspace's prepend_scheme "first" depends on it). Pieces are valid UTF-8.
  virtual void split(std::vector<std::string>& pieces, bool first_section) const = 0;
  // Invalid-UTF-8 byte runs skip splitting but still take the alphabet change a byte-level
  // pipeline makes, so that every byte reaches the model in the vocabulary's spelling.
  virtual void map_raw_bytes(std::string& bytes) const {}
};

// Builds the pre-tokenizer a tokenizer.json describes; a null config gives nullptr (the whole
// section is one word).
std::unique_ptr<PreTokenizer> make_pre_tokenizer(const nlohmann::json& config,
                                                 const json_fields::Where& where);

// The pattern GPT-2's ByteLevel pre-tokenizer uses when use_regex is true.
inline constexpr const char* kGpt2Pattern =
    R"('s|'t|'re|'ve|'m|'ll|'d| ?\p{L}+| ?\p{N}+| ?[^\s\p{L}\p{N}]+|\s+(?!\S)|\s+)";

}  // namespace vla::text
