// A small byte-level BPE trainer: builds a vocabulary from the project's own corpora
// (instructions, JSON commands) and writes it as a Hugging Face tokenizer.json that HfTokenizer
// (and the HF libraries) read back.
//
// The vocabulary always holds the 256 byte-level characters, so every byte string — valid
// UTF-8 or not — encodes, and decode(encode(x)) == x (after NFC when `nfc` is on). Merges are
// learned greedily: the most frequent adjacent pair over all pre-tokenized words, ties broken
// by the lower pair of ids, until `vocab_size` or until no pair reaches `min_frequency`.
// Deterministic: the same corpus and config give the same bytes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace vla::text {

// The pre-tokenizer split of Qwen2/2.5/3 (letters, single digits, punctuation runs, newlines).
inline constexpr const char* kQwen2SplitPattern =
    R"((?i:'s|'t|'re|'ve|'m|'ll|'d)|[^\r\n\p{L}\p{N}]?\p{L}+|\p{N}| ?[^\s\p{L}\p{N}]+[\r\n]*|\s*[\r\n]+|\s+(?!\S)|\s+)";

struct BpeTrainerConfig {
  std::size_t vocab_size = 4096;            // total: special tokens + 256 bytes + merges
  std::size_t min_frequency = 2;            // a pair seen fewer times is never merged
  std::vector<std::string> special_tokens;  // ids 0..k-1 in this order, matched in text
  std::string split_pattern = kQwen2SplitPattern;
  bool nfc = true;  // NFC-normalize before splitting

  // Throws vla::Error (kInvalidArgument) saying which field is wrong.
  void validate() const;
};

// Trains on `corpus` (one document per string) and returns the tokenizer.json text.
std::string train_bpe_tokenizer_json(const std::vector<std::string>& corpus,
                                     const BpeTrainerConfig& config);

// Trains and writes the tokenizer.json to `path` atomically.
void train_bpe_tokenizer(const std::vector<std::string>& corpus, const BpeTrainerConfig& config,
                         const std::filesystem::path& path);

}  // namespace vla::text
