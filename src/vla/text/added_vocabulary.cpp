#include "vla/text/added_vocabulary.h"

#include <utf8proc.h>

#include <algorithm>

#include "vla/text/utf8.h"

namespace vla::text {
namespace {

bool is_word_character(char32_t cp) {
  if (cp == U'_') return true;
  const auto category = utf8proc_category(static_cast<utf8proc_int32_t>(cp));
  return (category >= UTF8PROC_CATEGORY_LU && category <= UTF8PROC_CATEGORY_LO) ||
         (category >= UTF8PROC_CATEGORY_ND && category <= UTF8PROC_CATEGORY_NO);
}

// Start of the character that ends just before `pos` (pos > 0).
std::size_t previous_char_start(std::string_view text, std::size_t pos) {
  std::size_t start = pos - 1;
  while (start > 0 && pos - start < 4 && (static_cast<unsigned char>(text[start]) & 0xC0) == 0x80) {
    --start;
  }
  return utf8_char_length(text, start) == pos - start ? start : pos - 1;
}

// The code point ending at `pos`, or 0 when there is none or it is not well formed.
char32_t char_before(std::string_view text, std::size_t pos) {
  if (pos == 0) return 0;
  const std::size_t start = previous_char_start(text, pos);
  return utf8_char_length(text, start) == pos - start ? utf8_decode_at(text, start) : 0;
}

char32_t char_at(std::string_view text, std::size_t pos) {
  if (pos >= text.size() || utf8_char_length(text, pos) == 0) return 0;
  return utf8_decode_at(text, pos);
}

}  // namespace

AddedVocabulary::AddedVocabulary(std::vector<AddedToken> tokens) : tokens_(std::move(tokens)) {
  for (std::size_t i = 0; i < tokens_.size(); ++i) {
    index_of_id_[tokens_[i].id] = i;
    if (!tokens_[i].content.empty()) {
      by_first_byte_[static_cast<unsigned char>(tokens_[i].content[0])].push_back(i);
    }
  }
  for (auto& list : by_first_byte_) {
    std::stable_sort(list.begin(), list.end(), [&](std::size_t a, std::size_t b) {
      return tokens_[a].content.size() > tokens_[b].content.size();
    });
  }
}

std::vector<AddedVocabulary::Match> AddedVocabulary::find(std::string_view text,
                                                          bool parse_special) const {
  std::vector<Match> matches;
  if (tokens_.empty()) return matches;
  std::size_t previous_end = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    const AddedToken* found = nullptr;
    for (std::size_t index : by_first_byte_[static_cast<unsigned char>(text[pos])]) {
      const AddedToken& token = tokens_[index];
      if (token.special && !parse_special) continue;
      if (text.compare(pos, token.content.size(), token.content) != 0) continue;
      if (token.single_word && (is_word_character(char_before(text, pos)) ||
                                is_word_character(char_at(text, pos + token.content.size())))) {
        continue;
      }
      found = &token;
      break;
    }
    if (found == nullptr) {
      ++pos;
      continue;
    }
    std::size_t begin = pos, end = pos + found->content.size();
    if (found->lstrip) {
      while (begin > previous_end && is_unicode_whitespace(char_before(text, begin))) {
        begin = previous_char_start(text, begin);
      }
    }
    if (found->rstrip) {
      while (end < text.size() && is_unicode_whitespace(char_at(text, end))) {
        end += utf8_char_length(text, end);
      }
    }
    matches.push_back({begin, end, found});
    previous_end = end;
    pos = end;
  }
  return matches;
}

const AddedToken* AddedVocabulary::by_id(TokenId id) const {
  const auto it = index_of_id_.find(id);
  return it == index_of_id_.end() ? nullptr : &tokens_[it->second];
}

const AddedToken* AddedVocabulary::by_content(std::string_view content) const {
  if (content.empty()) return nullptr;
  for (std::size_t index : by_first_byte_[static_cast<unsigned char>(content[0])]) {
    if (tokens_[index].content == content) return &tokens_[index];
  }
  return nullptr;
}

}  // namespace vla::text
