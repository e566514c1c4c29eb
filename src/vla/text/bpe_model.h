// The BPE model of a tokenizer.json ("model": {"type": "BPE", ...}): one pre-tokenized word ->
// token ids, by starting from single characters and applying the ranked merges, lowest rank
// first. Handles unk_token / fuse_unk, byte_fallback (SentencePiece-style "<0x41>" tokens),
// continuing_subword_prefix, end_of_word_suffix and ignore_merges like the Hugging Face
// library. dropout is ignored: it is a training-time regularizer and encoding stays
// deterministic.
//
// Cost: O(n log n) in the word's length n (a heap of candidate merges), and each distinct word
// up to kMaxCachedWordBytes long is cached, so repeated words cost one hash lookup.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "vla/text/json_fields.h"
#include "vla/text/tokenizer.h"

namespace vla::text {

// Hash for string and string_view keys (heterogeneous look-up: a string_view needs no copy).
struct StringHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
};
using TokenViewMap = std::unordered_map<std::string_view, TokenId, StringHash>;

class BpeModel {
 public:
  static constexpr std::size_t kMaxCachedWordBytes = 256;
  static constexpr std::size_t kMaxCacheEntries = 100'000;

  // Parses the "model" object; throws vla::Error (kBadFile) naming the bad field.
  static std::unique_ptr<BpeModel> from_json(const nlohmann::json& model,
                                             const json_fields::Where& where);

  // Appends the ids of one word (in the vocabulary's alphabet) to `out`.
  void encode_word(std::string_view word, std::vector<TokenId>& out) const;

  std::optional<TokenId> token_to_id(std::string_view token) const;
  // The vocabulary string of `id`, or nullptr when the model has no such id.
  const std::string* id_to_token(TokenId id) const;
  // One past the largest id in the vocabulary.
  std::size_t id_bound() const { return id_to_token_.size(); }
  std::optional<TokenId> unk_id() const { return unk_id_; }
  bool byte_fallback() const { return byte_fallback_; }

 private:
  BpeModel() = default;
  void merge_word(std::string_view word, std::vector<TokenId>& out) const;

  struct Merge {
    std::uint32_t rank;
    TokenId result;
  };
  static std::uint64_t pair_key(TokenId left, TokenId right) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(left)) << 32) |
           static_cast<std::uint32_t>(right);
  }

  std::vector<std::string> id_to_token_;
  std::vector<bool> id_present_;
  std::deque<std::string> duplicate_spellings_;  // stable storage for a second token of one id
  TokenViewMap vocab_;                           // views into the two containers above
  std::unordered_map<std::uint64_t, Merge> merges_;
  std::optional<TokenId> unk_id_;
  std::array<TokenId, 256> byte_tokens_{};  // "<0xNN>" ids when byte_fallback, else -1
  bool byte_fallback_ = false;
  bool fuse_unk_ = false;
  bool ignore_merges_ = false;
  std::string continuing_subword_prefix_;
  std::string end_of_word_suffix_;

  mutable std::shared_mutex cache_mutex_;
  mutable std::unordered_map<std::string, std::vector<TokenId>, StringHash, std::equal_to<>> cache_;
};

}  // namespace vla::text
