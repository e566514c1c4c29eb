// HfTokenizer: a Hugging Face tokenizer.json (BPE model) — GPT-2, Qwen2/2.5/3 and SmolLM2
// byte-level BPE, and SentencePiece-style BPE with byte fallback (Llama 2 layout) — encoding to
// exactly the ids the reference library gives.
//
// encode(): added tokens are cut out first; each stretch between them is split into runs of
// valid UTF-8 and of invalid bytes; a valid run is normalized, pre-tokenized into words and each
// word BPE-encoded (cached per word); an invalid run is treated like an added-token boundary and
// its bytes go to the model as they are (byte-level: one byte-level character per byte; byte
// fallback: "<0xNN>" tokens; otherwise unk). The post-processor (BOS/EOS templates), truncation
// and padding sections are read past: callers add special tokens explicitly.
//
// Immutable after loading and safe to share between threads (the word cache is internally
// locked).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "vla/text/added_vocabulary.h"
#include "vla/text/bpe_model.h"
#include "vla/text/decoder.h"
#include "vla/text/normalizer.h"
#include "vla/text/pre_tokenizer.h"
#include "vla/text/tokenizer.h"

namespace vla::text {

class HfTokenizer final : public Tokenizer {
 public:
  // Reads tokenizer.json, plain or gzip-compressed. Throws vla::Error: kIo when the file cannot
  // be read, kBadFile (naming the file and field) when it is not a valid tokenizer.json.
  static std::unique_ptr<HfTokenizer> load(const std::filesystem::path& path);
  // Parses the text of a tokenizer.json; `source` names it in error messages.
  static std::unique_ptr<HfTokenizer> from_json(std::string_view json_text,
                                                std::string source = "tokenizer.json");

  std::vector<TokenId> encode(std::string_view text, bool parse_special = true) const override;
  std::string decode(const std::vector<TokenId>& ids) const override;
  std::size_t vocab_size() const override { return vocab_size_; }
  std::string token_text(TokenId id) const override;
  std::optional<TokenId> token_to_id(std::string_view token) const override;

  // The token as spelled in the vocabulary ("Ġhello", "▁the", "<|im_start|>").
  const std::string& token_string(TokenId id) const;
  const AddedVocabulary& added_tokens() const { return added_; }
  const BpeModel& model() const { return *model_; }

 private:
  HfTokenizer() = default;
  void encode_section(std::string_view section, bool at_start, std::vector<TokenId>& out) const;

  std::unique_ptr<Normalizer> normalizer_;
  std::unique_ptr<PreTokenizer> pre_tokenizer_;
  std::unique_ptr<BpeModel> model_;
  std::unique_ptr<Decoder> decoder_;
  AddedVocabulary added_;
  std::size_t vocab_size_ = 0;
};

}  // namespace vla::text
