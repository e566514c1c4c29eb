#include "vla/text/sentencepiece_tokenizer.h"

#include <sentencepiece_processor.h>

#include <algorithm>

#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::text {

SentencePieceTokenizer::SentencePieceTokenizer()
    : processor_(std::make_unique<sentencepiece::SentencePieceProcessor>()) {}

SentencePieceTokenizer::~SentencePieceTokenizer() = default;

std::unique_ptr<SentencePieceTokenizer> SentencePieceTokenizer::load(
    const std::filesystem::path& path) {
  return from_serialized(read_file(path), path.string());
}

std::unique_ptr<SentencePieceTokenizer> SentencePieceTokenizer::from_serialized(
    std::string_view model_proto, const std::string& source) {
  std::unique_ptr<SentencePieceTokenizer> tokenizer(new SentencePieceTokenizer());
  const auto status = tokenizer->processor_->LoadFromSerializedProto(
      absl::string_view(model_proto.data(), model_proto.size()));
  if (!status.ok()) {
    throw_bad_file(source + ": not a SentencePiece model (" + status.ToString() + ")");
  }
  auto& sp = *tokenizer->processor_;
  for (int id = 0; id < sp.GetPieceSize(); ++id) {
    if (sp.IsControl(id) || sp.IsUnknown(id)) {
      const std::string& piece = sp.IdToPiece(id);
      if (!piece.empty()) tokenizer->literal_specials_.emplace_back(piece, id);
    }
  }
  std::stable_sort(tokenizer->literal_specials_.begin(), tokenizer->literal_specials_.end(),
                   [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  return tokenizer;
}

std::vector<TokenId> SentencePieceTokenizer::encode(std::string_view text,
                                                    bool parse_special) const {
  std::vector<TokenId> ids;
  std::vector<int> section_ids;
  const auto encode_section = [&](std::string_view section) {
    if (section.empty()) return;
    const auto status =
        processor_->Encode(absl::string_view(section.data(), section.size()), &section_ids);
    if (!status.ok()) throw_invalid_argument("sentencepiece encode failed: " + status.ToString());
    ids.insert(ids.end(), section_ids.begin(), section_ids.end());
  };
  std::size_t start = 0;
  if (parse_special && !literal_specials_.empty()) {
    for (std::size_t pos = 0; pos < text.size();) {
      const auto it = std::find_if(
          literal_specials_.begin(), literal_specials_.end(),
          [&](const auto& s) { return text.compare(pos, s.first.size(), s.first) == 0; });
      if (it == literal_specials_.end()) {
        ++pos;
        continue;
      }
      encode_section(text.substr(start, pos - start));
      ids.push_back(it->second);
      pos += it->first.size();
      start = pos;
    }
  }
  encode_section(text.substr(start));
  return ids;
}

void SentencePieceTokenizer::check_id(TokenId id) const {
  if (id < 0 || id >= processor_->GetPieceSize()) {
    throw_invalid_argument("token id " + std::to_string(id) + " is not in the vocabulary (size " +
                           std::to_string(processor_->GetPieceSize()) + ")");
  }
}

std::string SentencePieceTokenizer::decode(const std::vector<TokenId>& ids) const {
  std::string text, piece_text;
  std::vector<int> run;
  const auto flush = [&] {
    if (run.empty()) return;
    const auto status = processor_->Decode(run, &piece_text);
    if (!status.ok()) throw_invalid_argument("sentencepiece decode failed: " + status.ToString());
    text += piece_text;
    run.clear();
  };
  for (TokenId id : ids) {
    check_id(id);
    if (processor_->IsControl(id)) {
      flush();
      text += processor_->IdToPiece(id);
    } else {
      run.push_back(id);
    }
  }
  flush();
  return text;
}

std::size_t SentencePieceTokenizer::vocab_size() const {
  return static_cast<std::size_t>(processor_->GetPieceSize());
}

std::string SentencePieceTokenizer::token_text(TokenId id) const {
  check_id(id);
  const std::string& piece = processor_->IdToPiece(id);
  if (processor_->IsControl(id) || processor_->IsUnknown(id)) return piece;
  if (processor_->IsByte(id) && piece.size() == 6) {
    return std::string(1, static_cast<char>(std::stoi(piece.substr(3, 2), nullptr, 16)));
  }
  // The word-boundary marker U+2581 spells a space.
  std::string text;
  for (std::size_t pos = 0; pos < piece.size();) {
    if (piece.compare(pos, 3, "\xE2\x96\x81") == 0) {
      text.push_back(' ');
      pos += 3;
    } else {
      text.push_back(piece[pos++]);
    }
  }
  return text;
}

std::optional<TokenId> SentencePieceTokenizer::token_to_id(std::string_view piece) const {
  const int id = processor_->PieceToId(absl::string_view(piece.data(), piece.size()));
  if (id < 0 || processor_->IdToPiece(id) != piece) return std::nullopt;
  return id;
}

}  // namespace vla::text
