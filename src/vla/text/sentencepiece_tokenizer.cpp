#include "vla/text/sentencepiece_tokenizer.h"

#include <algorithm>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/text/sentencepiece_plugin_loader.h"

namespace vla::text {

namespace {

// Takes ownership of a plugin-allocated message and returns it as a string.
std::string take_message(char* message) {
  std::string text = message ? message : "unknown error";
  sentencepiece_plugin().free_buffer(message);
  return text;
}

}  // namespace

SentencePieceTokenizer::SentencePieceTokenizer()
    : model_(nullptr, [](vla_spm* m) {
        if (m) sentencepiece_plugin().free(m);
      }) {}

SentencePieceTokenizer::~SentencePieceTokenizer() = default;

std::unique_ptr<SentencePieceTokenizer> SentencePieceTokenizer::load(
    const std::filesystem::path& path) {
  return from_serialized(read_file(path), path.string());
}

std::unique_ptr<SentencePieceTokenizer> SentencePieceTokenizer::from_serialized(
    std::string_view model_proto, const std::string& source) {
  const auto& plugin = sentencepiece_plugin();
  std::unique_ptr<SentencePieceTokenizer> tokenizer(new SentencePieceTokenizer());
  char* error = nullptr;
  vla_spm* handle = plugin.load(model_proto.data(), model_proto.size(), &error);
  if (handle == nullptr) {
    throw_bad_file(source + ": not a SentencePiece model (" + take_message(error) + ")");
  }
  tokenizer->model_.reset(handle);
  const int size = plugin.piece_size(handle);
  tokenizer->pieces_.reserve(size);
  tokenizer->kinds_.reserve(size);
  for (int id = 0; id < size; ++id) {
    std::size_t length = 0;
    char* piece = plugin.id_to_piece(handle, id, &length);
    tokenizer->pieces_.emplace_back(piece, length);
    plugin.free_buffer(piece);
    tokenizer->kinds_.push_back(plugin.piece_kind(handle, id));
    tokenizer->piece_ids_.emplace(tokenizer->pieces_.back(), id);
    if ((tokenizer->kinds_.back() & (VLA_SPM_CONTROL | VLA_SPM_UNKNOWN)) &&
        !tokenizer->pieces_.back().empty()) {
      tokenizer->literal_specials_.emplace_back(tokenizer->pieces_.back(), id);
    }
  }
  std::stable_sort(tokenizer->literal_specials_.begin(), tokenizer->literal_specials_.end(),
                   [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  return tokenizer;
}

std::vector<TokenId> SentencePieceTokenizer::encode(std::string_view text,
                                                    bool parse_special) const {
  const auto& plugin = sentencepiece_plugin();
  std::vector<TokenId> ids;
  const auto encode_section = [&](std::string_view section) {
    if (section.empty()) return;
    int* section_ids = nullptr;
    std::size_t count = 0;
    char* error = nullptr;
    if (plugin.encode(model_.get(), section.data(), section.size(), &section_ids, &count, &error) !=
        0) {
      throw_invalid_argument("sentencepiece encode failed: " + take_message(error));
    }
    ids.insert(ids.end(), section_ids, section_ids + count);
    plugin.free_buffer(section_ids);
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
  if (id < 0 || static_cast<std::size_t>(id) >= pieces_.size()) {
    throw_invalid_argument("token id " + std::to_string(id) + " is not in the vocabulary (size " +
                           std::to_string(pieces_.size()) + ")");
  }
}

std::string SentencePieceTokenizer::decode(const std::vector<TokenId>& ids) const {
  const auto& plugin = sentencepiece_plugin();
  std::string text;
  std::vector<int> run;
  const auto flush = [&] {
    if (run.empty()) return;
    char* piece_text = nullptr;
    std::size_t size = 0;
    char* error = nullptr;
    if (plugin.decode(model_.get(), run.data(), run.size(), &piece_text, &size, &error) != 0) {
      throw_invalid_argument("sentencepiece decode failed: " + take_message(error));
    }
    text.append(piece_text, size);
    plugin.free_buffer(piece_text);
    run.clear();
  };
  for (TokenId id : ids) {
    check_id(id);
    if (kinds_[id] & VLA_SPM_CONTROL) {
      flush();
      text += pieces_[id];
    } else {
      run.push_back(id);
    }
  }
  flush();
  return text;
}

std::size_t SentencePieceTokenizer::vocab_size() const {
  return pieces_.size();
}

std::string SentencePieceTokenizer::token_text(TokenId id) const {
  check_id(id);
  const std::string& piece = pieces_[id];
  if (kinds_[id] & (VLA_SPM_CONTROL | VLA_SPM_UNKNOWN)) return piece;
  if ((kinds_[id] & VLA_SPM_BYTE) && piece.size() == 6) {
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
  const auto it = piece_ids_.find(std::string(piece));
  if (it == piece_ids_.end()) return std::nullopt;
  return it->second;
}

}  // namespace vla::text
