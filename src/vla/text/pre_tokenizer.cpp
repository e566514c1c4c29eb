#include "vla/text/pre_tokenizer.h"

#include <algorithm>

#include "vla/text/byte_level.h"
#include "vla/text/regex.h"
#include "vla/text/utf8.h"

namespace vla::text {
namespace {

using json_fields::Where;
using nlohmann::json;
namespace jf = json_fields;

enum class Behavior { kRemoved, kIsolated, kMergedWithPrevious, kMergedWithNext, kContiguous };

Behavior parse_behavior(const json& config, const Where& where) {
  const std::string name =
      jf::require_string(jf::require(config, "behavior", where), where.field("behavior"));
  if (name == "Removed") return Behavior::kRemoved;
  if (name == "Isolated") return Behavior::kIsolated;
  if (name == "MergedWithPrevious") return Behavior::kMergedWithPrevious;
  if (name == "MergedWithNext") return Behavior::kMergedWithNext;
  if (name == "Contiguous") return Behavior::kContiguous;
  jf::fail(where.field("behavior"), "'" + name +
                                        "' is not one of Removed, Isolated, "
                                        "MergedWithPrevious, MergedWithNext, Contiguous");
}

// One stretch of a piece: a delimiter match or the text between two.
struct Segment {
  std::size_t begin, end;
  bool is_match;
};

// Cuts `piece` along `matches` and regroups the stretches as `behavior` says (the rules of
// tokenizers' SplitDelimiterBehavior), appending the non-empty results to `out`.
void split_by_matches(const std::string& piece,
                      const std::vector<std::pair<std::size_t, std::size_t>>& matches,
                      Behavior behavior, bool invert, std::vector<std::string>& out) {
  std::vector<Segment> segments;
  std::size_t last = 0;
  for (const auto& [begin, end] : matches) {
    if (begin > last) segments.push_back({last, begin, invert});
    segments.push_back({begin, end, !invert});
    last = end;
  }
  if (last < piece.size()) segments.push_back({last, piece.size(), invert});

  std::vector<Segment> grouped;
  switch (behavior) {
    case Behavior::kRemoved:
      for (const auto& s : segments) {
        if (!s.is_match) grouped.push_back(s);
      }
      break;
    case Behavior::kIsolated:
      grouped = segments;
      break;
    case Behavior::kMergedWithPrevious: {
      bool previous_match = false;
      for (const auto& s : segments) {
        if (s.is_match && !previous_match && !grouped.empty()) {
          grouped.back().end = s.end;
        } else {
          grouped.push_back(s);
        }
        previous_match = s.is_match;
      }
      break;
    }
    case Behavior::kMergedWithNext: {
      bool previous_match = false;
      for (auto it = segments.rbegin(); it != segments.rend(); ++it) {
        if (it->is_match && !previous_match && !grouped.empty()) {
          grouped.back().begin = it->begin;
        } else {
          grouped.push_back(*it);
        }
        previous_match = it->is_match;
      }
      std::reverse(grouped.begin(), grouped.end());
      break;
    }
    case Behavior::kContiguous: {
      bool previous_match = false;
      for (const auto& s : segments) {
        if (s.is_match && previous_match) {
          grouped.back().end = s.end;
        } else {
          grouped.push_back(s);
        }
        previous_match = s.is_match;
      }
      break;
    }
  }
  for (const auto& s : grouped) {
    if (s.end > s.begin) out.push_back(piece.substr(s.begin, s.end - s.begin));
  }
}

// Applies `fn(piece, out)` to every piece, replacing the list with the results.
template <typename Fn>
void refine(std::vector<std::string>& pieces, Fn&& fn) {
  std::vector<std::string> out;
  out.reserve(pieces.size());
  for (const auto& piece : pieces) fn(piece, out);
  pieces = std::move(out);
}

std::vector<std::pair<std::size_t, std::size_t>> find_literal(const std::string& text,
                                                              const std::string& literal) {
  std::vector<std::pair<std::size_t, std::size_t>> matches;
  if (literal.empty()) return matches;
  for (std::size_t at = text.find(literal); at != std::string::npos;
       at = text.find(literal, at + literal.size())) {
    matches.emplace_back(at, at + literal.size());
  }
  return matches;
}

class SplitPreTokenizer final : public PreTokenizer {
 public:
  SplitPreTokenizer(std::string literal, std::unique_ptr<Regex> regex, Behavior behavior,
                    bool invert)
      : literal_(std::move(literal)),
        regex_(std::move(regex)),
        behavior_(behavior),
        invert_(invert) {}
  void split(std::vector<std::string>& pieces, bool) const override {
    refine(pieces, [&](const std::string& piece, std::vector<std::string>& out) {
      split_by_matches(piece, regex_ ? regex_->find_all(piece) : find_literal(piece, literal_),
                       behavior_, invert_, out);
    });
  }

 private:
  std::string literal_;
  std::unique_ptr<Regex> regex_;
  Behavior behavior_;
  bool invert_;
};

class ByteLevelPreTokenizer final : public PreTokenizer {
 public:
  ByteLevelPreTokenizer(bool add_prefix_space, bool use_regex)
      : add_prefix_space_(add_prefix_space),
        regex_(use_regex ? std::make_unique<Regex>(kGpt2Pattern, "ByteLevel") : nullptr) {}
  void split(std::vector<std::string>& pieces, bool) const override {
    refine(pieces, [&](const std::string& piece, std::vector<std::string>& out) {
      std::string text = piece;
      if (add_prefix_space_ && (text.empty() || text[0] != ' ')) text.insert(0, 1, ' ');
      if (!regex_) {
        out.push_back(text);
        return;
      }
      split_by_matches(text, regex_->find_all(text), Behavior::kIsolated, false, out);
    });
    for (auto& piece : pieces) piece = bytes_to_byte_level(piece);
  }
  void map_raw_bytes(std::string& bytes) const override { bytes = bytes_to_byte_level(bytes); }

 private:
  bool add_prefix_space_;
  std::unique_ptr<Regex> regex_;
};

class MetaspacePreTokenizer final : public PreTokenizer {
 public:
  enum class Prepend { kAlways, kFirst, kNever };
  MetaspacePreTokenizer(std::string replacement, Prepend prepend, bool split)
      : replacement_(std::move(replacement)), prepend_(prepend), split_(split) {}
  void split(std::vector<std::string>& pieces, bool first_section) const override {
    refine(pieces, [&](const std::string& piece, std::vector<std::string>& out) {
      std::string text;
      for (char c : piece) {
        if (c == ' ') {
          text += replacement_;
        } else {
          text.push_back(c);
        }
      }
      const bool prepend =
          prepend_ == Prepend::kAlways || (prepend_ == Prepend::kFirst && first_section);
      if (prepend && text.compare(0, replacement_.size(), replacement_) != 0)
        text.insert(0, replacement_);
      if (!split_) {
        out.push_back(text);
        return;
      }
      split_by_matches(text, find_literal(text, replacement_), Behavior::kMergedWithNext, false,
                       out);
    });
  }

 private:
  std::string replacement_;
  Prepend prepend_;
  bool split_;
};

class RegexPreTokenizer final : public PreTokenizer {
 public:
  RegexPreTokenizer(const char* pattern, const char* name, Behavior behavior, bool invert)
      : regex_(pattern, name), behavior_(behavior), invert_(invert) {}
  void split(std::vector<std::string>& pieces, bool) const override {
    refine(pieces, [&](const std::string& piece, std::vector<std::string>& out) {
      split_by_matches(piece, regex_.find_all(piece), behavior_, invert_, out);
    });
  }

 private:
  Regex regex_;
  Behavior behavior_;
  bool invert_;
};

class SequencePreTokenizer final : public PreTokenizer {
 public:
  explicit SequencePreTokenizer(std::vector<std::unique_ptr<PreTokenizer>> steps)
      : steps_(std::move(steps)) {}
  void split(std::vector<std::string>& pieces, bool first_section) const override {
    for (const auto& step : steps_) step->split(pieces, first_section);
  }
  void map_raw_bytes(std::string& bytes) const override {
    for (const auto& step : steps_) step->map_raw_bytes(bytes);
  }

 private:
  std::vector<std::unique_ptr<PreTokenizer>> steps_;
};

}  // namespace

std::unique_ptr<PreTokenizer> make_pre_tokenizer(const json& config, const Where& where) {
  if (config.is_null()) return nullptr;
  jf::require_object(config, where);
  const std::string type =
      jf::require_string(jf::require(config, "type", where), where.field("type"));
  if (type == "Sequence") {
    const Where at = where.field("pretokenizers");
    const json& list = jf::require_array(jf::require(config, "pretokenizers", where), at);
    std::vector<std::unique_ptr<PreTokenizer>> steps;
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (auto step = make_pre_tokenizer(list[i], at.index(i))) steps.push_back(std::move(step));
    }
    return std::make_unique<SequencePreTokenizer>(std::move(steps));
  }
  if (type == "Split") {
    const Where at = where.field("pattern");
    const json& pattern = jf::require_object(jf::require(config, "pattern", where), at);
    const Behavior behavior = parse_behavior(config, where);
    const bool invert = jf::bool_or(config, "invert", false, where);
    if (const json* literal = jf::optional(pattern, "String")) {
      return std::make_unique<SplitPreTokenizer>(jf::require_string(*literal, at.field("String")),
                                                 nullptr, behavior, invert);
    }
    if (const json* regex = jf::optional(pattern, "Regex")) {
      const Where regex_at = at.field("Regex");
      return std::make_unique<SplitPreTokenizer>(
          "", std::make_unique<Regex>(jf::require_string(*regex, regex_at), regex_at.describe()),
          behavior, invert);
    }
    jf::fail(at, "must hold \"String\" or \"Regex\"");
  }
  if (type == "ByteLevel") {
    return std::make_unique<ByteLevelPreTokenizer>(
        jf::bool_or(config, "add_prefix_space", true, where),
        jf::bool_or(config, "use_regex", true, where));
  }
  if (type == "Metaspace") {
    const std::string replacement = jf::string_or(config, "replacement", "\xE2\x96\x81", where);
    if (!is_valid_utf8(replacement) || replacement.empty() ||
        utf8_char_length(replacement, 0) != replacement.size()) {
      jf::fail(where.field("replacement"), "must be one character");
    }
    auto prepend = MetaspacePreTokenizer::Prepend::kAlways;
    if (const json* scheme = jf::optional(config, "prepend_scheme")) {
      const std::string name = jf::require_string(*scheme, where.field("prepend_scheme"));
      if (name == "always") {
        prepend = MetaspacePreTokenizer::Prepend::kAlways;
      } else if (name == "first") {
        prepend = MetaspacePreTokenizer::Prepend::kFirst;
      } else if (name == "never") {
        prepend = MetaspacePreTokenizer::Prepend::kNever;
      } else {
        jf::fail(where.field("prepend_scheme"),
                 "'" + name + "' is not one of always, first, never");
      }
    } else if (!jf::bool_or(config, "add_prefix_space", true, where)) {
      prepend = MetaspacePreTokenizer::Prepend::kNever;  // the older spelling of the same choice
    }
    return std::make_unique<MetaspacePreTokenizer>(replacement, prepend,
                                                   jf::bool_or(config, "split", true, where));
  }
  if (type == "Whitespace") {
    return std::make_unique<RegexPreTokenizer>(R"(\w+|[^\w\s]+)", "Whitespace", Behavior::kRemoved,
                                               true);
  }
  if (type == "WhitespaceSplit") {
    return std::make_unique<RegexPreTokenizer>(R"(\s+)", "WhitespaceSplit", Behavior::kRemoved,
                                               false);
  }
  if (type == "Digits") {
    const bool individual = jf::bool_or(config, "individual_digits", false, where);
    return std::make_unique<RegexPreTokenizer>(individual ? R"(\p{N})" : R"(\p{N}+)", "Digits",
                                               Behavior::kIsolated, false);
  }
  if (type == "Punctuation") {
    const Behavior behavior =
        jf::optional(config, "behavior") ? parse_behavior(config, where) : Behavior::kIsolated;
    return std::make_unique<RegexPreTokenizer>(R"([\p{P}\x21-\x2F\x3A-\x40\x5B-\x60\x7B-\x7E])",
                                               "Punctuation", behavior, false);
  }
  jf::fail(where.field("type"),
           "'" + type +
               "' is not supported (supported: Sequence, Split, "
               "ByteLevel, Metaspace, Whitespace, WhitespaceSplit, Digits, Punctuation)");
}

}  // namespace vla::text
