// What decode(encode(x)) gives for an NFC tokenizer: valid UTF-8 runs NFC-normalized (which
// changes e.g. CJK compatibility ideographs, U+FA07 -> U+8F3B), invalid bytes unchanged.
#pragma once

#include <string>
#include <string_view>

#include "vla/text/normalizer.h"
#include "vla/text/utf8.h"

namespace vla::text {

inline std::string nfc_round_trip(std::string_view text) {
  std::string expected;
  for (const auto& run : split_utf8_runs(text)) {
    expected += run.valid ? unicode_normalize(run.bytes, NormalForm::kNfc) : std::string(run.bytes);
  }
  return expected;
}

}  // namespace vla::text
