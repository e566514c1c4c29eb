// Decoders of tokenizer.json ("decoder": {...}): token strings -> text. Supported types:
// ByteLevel, ByteFallback, Metaspace, Replace, Fuse, Strip, BPEDecoder, Sequence; any other type
// is a kBadFile error naming it.
//
// One deliberate difference from the Hugging Face library: bytes that do not form valid UTF-8
// (a byte-level token cut in the middle of a character, a lone "<0xFF>") are returned as they
// are instead of as U+FFFD, so decode(encode(x)) == x holds for every byte string x; use
// to_valid_utf8() (utf8.h) for display.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/text/json_fields.h"

namespace vla::text {

class Decoder {
 public:
  virtual ~Decoder() = default;
  // Rewrites the token strings in place (HF's decode_chain). `whole_sequence` is false when one
  // token is decoded on its own for its surface form (Tokenizer::token_text): steps that only
  // make sense at the start of a text (Strip, Metaspace's prefix-space removal) are skipped.
  virtual void decode_chain(std::vector<std::string>& tokens, bool whole_sequence) const = 0;
};

// Builds the decoder a tokenizer.json describes; a null config gives nullptr (concatenation).
std::unique_ptr<Decoder> make_decoder(const nlohmann::json& config,
                                      const json_fields::Where& where);

}  // namespace vla::text
