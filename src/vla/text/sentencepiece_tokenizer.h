// SentencePieceTokenizer: a SentencePiece model file (tokenizer.model of Gemma, PaliGemma,
// Llama 1/2, T5; BPE or unigram) through Debian's libsentencepiece, behind the Tokenizer
// interface. Ids are the library's own.
//
// Additions on top of the library, so that it behaves like the other tokenizers:
// - encode(text, parse_special = true) also cuts control pieces ("<s>", "</s>", ...) and the
//   unknown piece written literally in `text` out first and maps them to their ids (the library
//   never matches control pieces in text); each stretch between them is encoded on its own.
// - decode() spells control pieces as their text instead of dropping them, so that
//   decode(encode(x)) == x whenever the model's normalization leaves x unchanged.
// Invalid UTF-8: the library's normalizer turns each ill-formed byte into U+FFFD before
// encoding (tests/text/sentencepiece_tokenizer_test.cpp pins this down).
//
// The library runs inside a plugin (sentencepiece_plugin.h explains the protobuf clash that
// makes this necessary); pieces and their kinds are copied out once at load time.
//
// Immutable after loading; encode/decode are safe to call from several threads.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "vla/text/tokenizer.h"

struct vla_spm;  // sentencepiece_plugin.h

namespace vla::text {

class SentencePieceTokenizer final : public Tokenizer {
 public:
  // Loads a serialized ModelProto (the .model file). kIo when unreadable, kBadFile when the
  // bytes are not a SentencePiece model.
  static std::unique_ptr<SentencePieceTokenizer> load(const std::filesystem::path& path);
  static std::unique_ptr<SentencePieceTokenizer> from_serialized(
      std::string_view model_proto, const std::string& source = "model");
  ~SentencePieceTokenizer() override;

  std::vector<TokenId> encode(std::string_view text, bool parse_special = true) const override;
  std::string decode(const std::vector<TokenId>& ids) const override;
  std::size_t vocab_size() const override;
  std::string token_text(TokenId id) const override;
  // Looks a piece up as spelled in the model ("▁the", "<s>", "<0x41>").
  std::optional<TokenId> token_to_id(std::string_view piece) const override;

 private:
  SentencePieceTokenizer();
  void check_id(TokenId id) const;

  std::unique_ptr<vla_spm, void (*)(vla_spm*)> model_;  // the plugin's handle
  std::vector<std::string> pieces_;                     // as the model spells them
  std::vector<int> kinds_;                              // vla_spm_piece_kind bits per id
  std::unordered_map<std::string, TokenId> piece_ids_;
  std::vector<std::pair<std::string, TokenId>> literal_specials_;  // longest first
};

}  // namespace vla::text
