#include "vla/text/normalizer.h"

#include <utf8proc.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "vla/core/error.h"
#include "vla/text/regex.h"
#include "vla/text/utf8.h"

namespace vla::text {
namespace {

using json_fields::Where;
using nlohmann::json;

class UnicodeNormalizer final : public Normalizer {
 public:
  explicit UnicodeNormalizer(NormalForm form) : form_(form) {}
  std::string normalize(std::string text) const override { return unicode_normalize(text, form_); }

 private:
  NormalForm form_;
};

class LowercaseNormalizer final : public Normalizer {
 public:
  std::string normalize(std::string text) const override {
    std::string out;
    out.reserve(text.size());
    for (std::size_t pos = 0; pos < text.size();) {
      const std::size_t n = utf8_char_length(text, pos);
      utf8_append(out, static_cast<char32_t>(utf8proc_tolower(utf8_decode_at(text, pos))));
      pos += n;
    }
    return out;
  }
};

class PrependNormalizer final : public Normalizer {
 public:
  explicit PrependNormalizer(std::string prefix) : prefix_(std::move(prefix)) {}
  std::string normalize(std::string text) const override {
    return text.empty() ? text : prefix_ + text;  // as in HF: nothing is added to empty text
  }

 private:
  std::string prefix_;
};

// Replace: every occurrence of a literal string (or regex match) becomes `content`.
class ReplaceNormalizer final : public Normalizer {
 public:
  ReplaceNormalizer(std::string literal, std::unique_ptr<Regex> regex, std::string content)
      : literal_(std::move(literal)), regex_(std::move(regex)), content_(std::move(content)) {}
  std::string normalize(std::string text) const override {
    std::vector<std::pair<std::size_t, std::size_t>> spans;
    if (regex_) {
      spans = regex_->find_all(text);
    } else if (!literal_.empty()) {
      for (std::size_t at = text.find(literal_); at != std::string::npos;
           at = text.find(literal_, at + literal_.size())) {
        spans.emplace_back(at, at + literal_.size());
      }
    }
    if (spans.empty()) return text;
    std::string out;
    std::size_t last = 0;
    for (const auto& [begin, end] : spans) {
      out.append(text, last, begin - last);
      out.append(content_);
      last = end;
    }
    out.append(text, last);
    return out;
  }

 private:
  std::string literal_;
  std::unique_ptr<Regex> regex_;
  std::string content_;
};

class StripNormalizer final : public Normalizer {
 public:
  StripNormalizer(bool left, bool right) : left_(left), right_(right) {}
  std::string normalize(std::string text) const override {
    std::size_t begin = 0, end = text.size();
    if (left_) {
      while (begin < end) {
        const std::size_t n = utf8_char_length(text, begin);
        if (!is_unicode_whitespace(utf8_decode_at(text, begin))) break;
        begin += n;
      }
    }
    if (right_) {
      while (end > begin) {
        std::size_t start = end - 1;
        while (start > begin && (static_cast<unsigned char>(text[start]) & 0xC0) == 0x80) --start;
        if (!is_unicode_whitespace(utf8_decode_at(text, start))) break;
        end = start;
      }
    }
    return text.substr(begin, end - begin);
  }

 private:
  bool left_, right_;
};

class SequenceNormalizer final : public Normalizer {
 public:
  explicit SequenceNormalizer(std::vector<std::unique_ptr<Normalizer>> steps)
      : steps_(std::move(steps)) {}
  std::string normalize(std::string text) const override {
    for (const auto& step : steps_) text = step->normalize(std::move(text));
    return text;
  }

 private:
  std::vector<std::unique_ptr<Normalizer>> steps_;
};

}  // namespace

std::string unicode_normalize(std::string_view text, NormalForm form) {
  // ASCII is invariant under every normal form; most instructions are ASCII.
  if (std::all_of(text.begin(), text.end(), [](char c) { return (c & 0x80) == 0; })) {
    return std::string(text);
  }
  int options = UTF8PROC_STABLE;
  switch (form) {
    case NormalForm::kNfc:
      options |= UTF8PROC_COMPOSE;
      break;
    case NormalForm::kNfd:
      options |= UTF8PROC_DECOMPOSE;
      break;
    case NormalForm::kNfkc:
      options |= UTF8PROC_COMPOSE | UTF8PROC_COMPAT;
      break;
    case NormalForm::kNfkd:
      options |= UTF8PROC_DECOMPOSE | UTF8PROC_COMPAT;
      break;
  }
  utf8proc_uint8_t* result = nullptr;
  // Passing the length (no UTF8PROC_NULLTERM) keeps embedded NUL characters.
  const utf8proc_ssize_t n = utf8proc_map(reinterpret_cast<const utf8proc_uint8_t*>(text.data()),
                                          static_cast<utf8proc_ssize_t>(text.size()), &result,
                                          static_cast<utf8proc_option_t>(options));
  if (n < 0) {
    throw_invalid_argument(std::string("unicode normalization failed: ") + utf8proc_errmsg(n));
  }
  std::string out(reinterpret_cast<const char*>(result), static_cast<std::size_t>(n));
  std::free(result);
  return out;
}

std::unique_ptr<Normalizer> make_normalizer(const json& config, const Where& where) {
  if (config.is_null()) return nullptr;
  json_fields::require_object(config, where);
  const std::string type =
      json_fields::require_string(json_fields::require(config, "type", where), where.field("type"));
  if (type == "NFC") return std::make_unique<UnicodeNormalizer>(NormalForm::kNfc);
  if (type == "NFD") return std::make_unique<UnicodeNormalizer>(NormalForm::kNfd);
  if (type == "NFKC") return std::make_unique<UnicodeNormalizer>(NormalForm::kNfkc);
  if (type == "NFKD") return std::make_unique<UnicodeNormalizer>(NormalForm::kNfkd);
  if (type == "Lowercase") return std::make_unique<LowercaseNormalizer>();
  if (type == "Prepend") {
    return std::make_unique<PrependNormalizer>(json_fields::require_string(
        json_fields::require(config, "prepend", where), where.field("prepend")));
  }
  if (type == "Replace") {
    const Where at = where.field("pattern");
    const json& pattern =
        json_fields::require_object(json_fields::require(config, "pattern", where), at);
    std::string content = json_fields::require_string(
        json_fields::require(config, "content", where), where.field("content"));
    if (const json* literal = json_fields::optional(pattern, "String")) {
      return std::make_unique<ReplaceNormalizer>(
          json_fields::require_string(*literal, at.field("String")), nullptr, std::move(content));
    }
    if (const json* regex = json_fields::optional(pattern, "Regex")) {
      const Where regex_at = at.field("Regex");
      return std::make_unique<ReplaceNormalizer>(
          "",
          std::make_unique<Regex>(json_fields::require_string(*regex, regex_at),
                                  regex_at.describe()),
          std::move(content));
    }
    json_fields::fail(at, "must hold \"String\" or \"Regex\"");
  }
  if (type == "Strip") {
    return std::make_unique<StripNormalizer>(
        json_fields::bool_or(config, "strip_left", true, where),
        json_fields::bool_or(config, "strip_right", true, where));
  }
  if (type == "Sequence") {
    const Where at = where.field("normalizers");
    const json& list =
        json_fields::require_array(json_fields::require(config, "normalizers", where), at);
    std::vector<std::unique_ptr<Normalizer>> steps;
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (auto step = make_normalizer(list[i], at.index(i))) steps.push_back(std::move(step));
    }
    return std::make_unique<SequenceNormalizer>(std::move(steps));
  }
  json_fields::fail(where.field("type"),
                    "'" + type +
                        "' is not supported (supported: NFC, NFD, NFKC, NFKD, Lowercase, "
                        "Prepend, Replace, Strip, Sequence)");
}

}  // namespace vla::text
