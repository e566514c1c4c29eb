// Tokenizer: the interface every tokenizer in vla::text implements (byte-level BPE from a
// Hugging Face tokenizer.json, SentencePiece, the project's own trained BPE). Policies hold one
// through this interface so that the model code does not care which kind it is.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vla::text {

using TokenId = std::int32_t;

class Tokenizer {
 public:
  virtual ~Tokenizer() = default;

  // Text -> ids. Special tokens written literally in `text` (e.g. "<|im_start|>") are matched
  // only when `parse_special` is true.
  virtual std::vector<TokenId> encode(std::string_view text, bool parse_special = true) const = 0;
  // Ids -> text; ids out of range throw vla::Error (kInvalidArgument).
  virtual std::string decode(const std::vector<TokenId>& ids) const = 0;

  virtual std::size_t vocab_size() const = 0;
  // The exact token string of an id (its surface form after byte decoding), for
  // grammar-constrained decoding that must know what each token spells.
  virtual std::string token_text(TokenId id) const = 0;
  // Looks a token up as the vocabulary spells it ("Ġhello" in byte-level BPE, "▁hello" in
  // SentencePiece, "<|im_start|>" for added tokens); nullopt when there is no such token.
  virtual std::optional<TokenId> token_to_id(std::string_view token) const = 0;
};

}  // namespace vla::text
