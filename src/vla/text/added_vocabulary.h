// Added tokens of a tokenizer.json ("added_tokens": [...]): strings such as "<|im_start|>" that
// are cut out of the input before normalization and map straight to their ids.
//
// Matching follows the Hugging Face library: leftmost match first, the longest one where several
// start at the same place; `single_word` tokens only match between non-word characters; `lstrip`
// and `rstrip` swallow the white space beside the match. One simplification: every added token
// is matched in the raw input, also those marked `normalized` (HF matches those in the
// normalized text; the two differ only for tokens that normalization would change).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "vla/text/tokenizer.h"

namespace vla::text {

struct AddedToken {
  TokenId id = 0;
  std::string content;
  bool special = false;  // matched only when encode(..., parse_special = true)
  bool lstrip = false;
  bool rstrip = false;
  bool single_word = false;
  bool normalized = false;
};

class AddedVocabulary {
 public:
  AddedVocabulary() = default;
  explicit AddedVocabulary(std::vector<AddedToken> tokens);

  // One occurrence: the bytes [begin, end) it consumes (stripped white space included).
  struct Match {
    std::size_t begin;
    std::size_t end;
    const AddedToken* token;
  };
  // All occurrences in `text`, left to right, non-overlapping. Special tokens are skipped when
  // `parse_special` is false; non-special added tokens are always matched (as in HF).
  std::vector<Match> find(std::string_view text, bool parse_special) const;

  const AddedToken* by_id(TokenId id) const;
  const AddedToken* by_content(std::string_view content) const;
  const std::vector<AddedToken>& tokens() const { return tokens_; }
  bool empty() const { return tokens_.empty(); }

 private:
  std::vector<AddedToken> tokens_;
  std::array<std::vector<std::size_t>, 256> by_first_byte_;  // indices, longest content first
  std::unordered_map<TokenId, std::size_t> index_of_id_;
};

}  // namespace vla::text
