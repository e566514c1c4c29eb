// Normalizers of tokenizer.json ("normalizer": {...}): text -> text before pre-tokenization.
// Supported types: NFC, NFD, NFKC, NFKD (utf8proc, Unicode 15), Lowercase, Prepend, Replace
// (String or Regex pattern), Strip, Sequence. Any other type is a kBadFile error naming it.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "vla/text/json_fields.h"

namespace vla::text {

class Normalizer {
 public:
  virtual ~Normalizer() = default;
  // `text` is valid UTF-8 and so is the result.
  virtual std::string normalize(std::string text) const = 0;
};

// Builds the normalizer a tokenizer.json describes; a null config gives nullptr (no-op).
std::unique_ptr<Normalizer> make_normalizer(const nlohmann::json& config,
                                            const json_fields::Where& where);

// Unicode normal forms, also used by the BPE trainer.
enum class NormalForm { kNfc, kNfd, kNfkc, kNfkd };
std::string unicode_normalize(std::string_view text, NormalForm form);

}  // namespace vla::text
