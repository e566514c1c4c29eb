// A compiled Unicode regular expression (PCRE2, UTF + UCP mode, JIT when available), for the
// pre-tokenizer patterns of tokenizer.json. PCRE2 is a backtracking engine with Perl syntax, the
// same family as the Oniguruma engine the Hugging Face library uses, so look-arounds such as
// `\s+(?!\S)` and `(?i:...)` groups mean the same thing.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vla::text {

class Regex {
 public:
  // Throws vla::Error (kBadFile) naming `what` (e.g. "pre_tokenizer.pattern.Regex") when the
  // pattern does not compile.
  Regex(std::string_view pattern, std::string_view what);
  ~Regex();
  Regex(const Regex&) = delete;
  Regex& operator=(const Regex&) = delete;

  // Byte ranges [begin, end) of the successive non-overlapping, non-empty matches in `text`,
  // which must be valid UTF-8. Safe to call from several threads at once.
  std::vector<std::pair<std::size_t, std::size_t>> find_all(std::string_view text) const;

  const std::string& pattern() const { return pattern_; }

 private:
  std::string pattern_;
  struct Compiled;
  std::unique_ptr<Compiled> compiled_;
};

}  // namespace vla::text
