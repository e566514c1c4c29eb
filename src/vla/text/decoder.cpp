#include "vla/text/decoder.h"

#include "vla/text/byte_level.h"
#include "vla/text/regex.h"
#include "vla/text/utf8.h"

namespace vla::text {
namespace {

using json_fields::Where;
using nlohmann::json;
namespace jf = json_fields;

std::string replace_all(const std::string& text, const std::string& from, const std::string& to) {
  if (from.empty()) return text;
  std::string out;
  std::size_t last = 0;
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, last)) {
    out.append(text, last, at - last);
    out.append(to);
    last = at + from.size();
  }
  out.append(text, last);
  return out;
}

void fuse(std::vector<std::string>& tokens) {
  std::string joined;
  for (const auto& t : tokens) joined += t;
  tokens.clear();
  tokens.push_back(std::move(joined));
}

class ByteLevelDecoder final : public Decoder {
 public:
  void decode_chain(std::vector<std::string>& tokens, bool) const override {
    // A token with a character outside the byte alphabet (an added token like "<|im_start|>"
    // mostly is inside it) keeps its own UTF-8 bytes, as in the reference.
    for (auto& token : tokens) {
      if (auto bytes = byte_level_to_bytes(token)) token = std::move(*bytes);
    }
    fuse(tokens);
  }
};

class ByteFallbackDecoder final : public Decoder {
 public:
  void decode_chain(std::vector<std::string>& tokens, bool) const override {
    std::vector<std::string> out;
    std::string bytes;
    bool in_bytes = false;
    for (auto& token : tokens) {
      const int byte = parse_byte_token(token);
      if (byte >= 0) {
        bytes.push_back(static_cast<char>(byte));
        in_bytes = true;
        continue;
      }
      if (in_bytes) {
        out.push_back(std::move(bytes));
        bytes.clear();
        in_bytes = false;
      }
      out.push_back(std::move(token));
    }
    if (in_bytes) out.push_back(std::move(bytes));
    tokens = std::move(out);
  }

 private:
  static int parse_byte_token(const std::string& t) {
    if (t.size() != 6 || t.compare(0, 3, "<0x") != 0 || t[5] != '>') return -1;
    int value = 0;
    for (int i = 3; i < 5; ++i) {
      const char c = t[i];
      const int digit = c >= '0' && c <= '9' ? c - '0' : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
      if (digit < 0) return -1;
      value = value * 16 + digit;
    }
    return value;
  }
};

class MetaspaceDecoder final : public Decoder {
 public:
  MetaspaceDecoder(std::string replacement, bool strip_prefix)
      : replacement_(std::move(replacement)), strip_prefix_(strip_prefix) {}
  void decode_chain(std::vector<std::string>& tokens, bool whole_sequence) const override {
    for (std::size_t i = 0; i < tokens.size(); ++i) {
      tokens[i] = replace_all(tokens[i], replacement_, " ");
      if (whole_sequence && strip_prefix_ && i == 0 && !tokens[i].empty() && tokens[i][0] == ' ') {
        tokens[i].erase(0, 1);
      }
    }
  }

 private:
  std::string replacement_;
  bool strip_prefix_;
};

class ReplaceDecoder final : public Decoder {
 public:
  ReplaceDecoder(std::string literal, std::unique_ptr<Regex> regex, std::string content)
      : literal_(std::move(literal)), regex_(std::move(regex)), content_(std::move(content)) {}
  void decode_chain(std::vector<std::string>& tokens, bool) const override {
    for (auto& token : tokens) {
      if (!regex_) {
        token = replace_all(token, literal_, content_);
        continue;
      }
      if (!is_valid_utf8(token)) continue;  // the regex engine needs UTF-8; bytes pass through
      std::string out;
      std::size_t last = 0;
      for (const auto& [begin, end] : regex_->find_all(token)) {
        out.append(token, last, begin - last);
        out.append(content_);
        last = end;
      }
      out.append(token, last);
      token = std::move(out);
    }
  }

 private:
  std::string literal_;
  std::unique_ptr<Regex> regex_;
  std::string content_;
};

class FuseDecoder final : public Decoder {
 public:
  void decode_chain(std::vector<std::string>& tokens, bool) const override { fuse(tokens); }
};

// Strip: removes up to `start` leading and `stop` trailing copies of one character per token.
class StripDecoder final : public Decoder {
 public:
  StripDecoder(std::string content, std::size_t start, std::size_t stop)
      : content_(std::move(content)), start_(start), stop_(stop) {}
  void decode_chain(std::vector<std::string>& tokens, bool whole_sequence) const override {
    if (!whole_sequence || content_.empty()) return;
    for (auto& token : tokens) {
      std::size_t begin = 0, end = token.size();
      for (std::size_t i = 0; i < start_ && token.compare(begin, content_.size(), content_) == 0;
           ++i) {
        begin += content_.size();
      }
      for (std::size_t i = 0; i < stop_ && end >= begin + content_.size() &&
                              token.compare(end - content_.size(), content_.size(), content_) == 0;
           ++i) {
        end -= content_.size();
      }
      token = token.substr(begin, end - begin);
    }
  }

 private:
  std::string content_;
  std::size_t start_, stop_;
};

class BpeSuffixDecoder final : public Decoder {
 public:
  explicit BpeSuffixDecoder(std::string suffix) : suffix_(std::move(suffix)) {}
  void decode_chain(std::vector<std::string>& tokens, bool whole_sequence) const override {
    for (std::size_t i = 0; i < tokens.size(); ++i) {
      const bool last = whole_sequence && i + 1 == tokens.size();
      tokens[i] = replace_all(tokens[i], suffix_, last ? "" : " ");
    }
  }

 private:
  std::string suffix_;
};

class SequenceDecoder final : public Decoder {
 public:
  explicit SequenceDecoder(std::vector<std::unique_ptr<Decoder>> steps)
      : steps_(std::move(steps)) {}
  void decode_chain(std::vector<std::string>& tokens, bool whole_sequence) const override {
    for (const auto& step : steps_) step->decode_chain(tokens, whole_sequence);
  }

 private:
  std::vector<std::unique_ptr<Decoder>> steps_;
};

}  // namespace

std::unique_ptr<Decoder> make_decoder(const json& config, const Where& where) {
  if (config.is_null()) return nullptr;
  jf::require_object(config, where);
  const std::string type =
      jf::require_string(jf::require(config, "type", where), where.field("type"));
  if (type == "ByteLevel") return std::make_unique<ByteLevelDecoder>();
  if (type == "ByteFallback") return std::make_unique<ByteFallbackDecoder>();
  if (type == "Fuse") return std::make_unique<FuseDecoder>();
  if (type == "Metaspace") {
    bool strip_prefix = jf::bool_or(config, "add_prefix_space", true, where);
    if (const json* scheme = jf::optional(config, "prepend_scheme")) {
      strip_prefix = jf::require_string(*scheme, where.field("prepend_scheme")) != "never";
    }
    return std::make_unique<MetaspaceDecoder>(
        jf::string_or(config, "replacement", "\xE2\x96\x81", where), strip_prefix);
  }
  if (type == "Replace") {
    const Where at = where.field("pattern");
    const json& pattern = jf::require_object(jf::require(config, "pattern", where), at);
    std::string content =
        jf::require_string(jf::require(config, "content", where), where.field("content"));
    if (const json* literal = jf::optional(pattern, "String")) {
      return std::make_unique<ReplaceDecoder>(jf::require_string(*literal, at.field("String")),
                                              nullptr, std::move(content));
    }
    if (const json* regex = jf::optional(pattern, "Regex")) {
      const Where regex_at = at.field("Regex");
      return std::make_unique<ReplaceDecoder>(
          "", std::make_unique<Regex>(jf::require_string(*regex, regex_at), regex_at.describe()),
          std::move(content));
    }
    jf::fail(at, "must hold \"String\" or \"Regex\"");
  }
  if (type == "Strip") {
    const auto count = [&](std::string_view key) {
      const json* value = jf::optional(config, key);
      const long long n = value ? jf::require_integer(*value, where.field(key)) : 0;
      if (n < 0) jf::fail(where.field(key), "must not be negative");
      return static_cast<std::size_t>(n);
    };
    return std::make_unique<StripDecoder>(jf::string_or(config, "content", " ", where),
                                          count("start"), count("stop"));
  }
  if (type == "BPEDecoder") {
    return std::make_unique<BpeSuffixDecoder>(jf::string_or(config, "suffix", "</w>", where));
  }
  if (type == "Sequence") {
    const Where at = where.field("decoders");
    const json& list = jf::require_array(jf::require(config, "decoders", where), at);
    std::vector<std::unique_ptr<Decoder>> steps;
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (auto step = make_decoder(list[i], at.index(i))) steps.push_back(std::move(step));
    }
    return std::make_unique<SequenceDecoder>(std::move(steps));
  }
  jf::fail(where.field("type"), "'" + type +
                                    "' is not supported (supported: ByteLevel, ByteFallback, "
                                    "Metaspace, Replace, Fuse, Strip, BPEDecoder, Sequence)");
}

}  // namespace vla::text
