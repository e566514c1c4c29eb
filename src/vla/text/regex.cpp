#define PCRE2_CODE_UNIT_WIDTH 8
#include "vla/text/regex.h"

#include <pcre2.h>

#include "vla/core/error.h"
#include "vla/text/utf8.h"

namespace vla::text {

struct Regex::Compiled {
  pcre2_code* code = nullptr;
};

namespace {

// Per-thread match scratch: PCRE2 match data and a JIT stack large enough for long inputs
// (a 1 MB run of spaces against `\s+(?!\S)` needs more than the 32 KiB default).
struct MatchScratch {
  pcre2_match_data* data = pcre2_match_data_create(16, nullptr);
  pcre2_jit_stack* jit_stack = pcre2_jit_stack_create(64 * 1024, 16 * 1024 * 1024, nullptr);
  pcre2_match_context* context = pcre2_match_context_create(nullptr);
  MatchScratch() {
    if (jit_stack != nullptr) pcre2_jit_stack_assign(context, nullptr, jit_stack);
    // The interpreter (used when JIT is unavailable) gets generous limits for the same reason.
    pcre2_set_heap_limit(context, 1024 * 1024);  // KiB
    pcre2_set_match_limit(context, 100'000'000);
  }
  ~MatchScratch() {
    pcre2_match_context_free(context);
    pcre2_jit_stack_free(jit_stack);
    pcre2_match_data_free(data);
  }
};

std::string pcre2_message(int code) {
  PCRE2_UCHAR buffer[256];
  pcre2_get_error_message(code, buffer, sizeof(buffer));
  return reinterpret_cast<const char*>(buffer);
}

}  // namespace

Regex::Regex(std::string_view pattern, std::string_view what)
    : pattern_(pattern), compiled_(std::make_unique<Compiled>()) {
  int error = 0;
  PCRE2_SIZE offset = 0;
  compiled_->code = pcre2_compile(reinterpret_cast<PCRE2_SPTR>(pattern_.data()), pattern_.size(),
                                  PCRE2_UTF | PCRE2_UCP, &error, &offset, nullptr);
  if (compiled_->code == nullptr) {
    throw_bad_file(std::string(what) + ": regex does not compile at offset " +
                   std::to_string(offset) + ": " + pcre2_message(error) + " (pattern: " + pattern_ +
                   ")");
  }
  pcre2_jit_compile(compiled_->code, PCRE2_JIT_COMPLETE);  // best effort; falls back to interpreter
}

Regex::~Regex() {
  if (compiled_) pcre2_code_free(compiled_->code);
}

std::vector<std::pair<std::size_t, std::size_t>> Regex::find_all(std::string_view text) const {
  thread_local MatchScratch scratch;
  std::vector<std::pair<std::size_t, std::size_t>> matches;
  const auto* subject = reinterpret_cast<PCRE2_SPTR>(text.data());
  std::size_t start = 0;
  while (start <= text.size()) {
    // The caller guarantees valid UTF-8, so PCRE2 need not re-check it on every call.
    const int rc = pcre2_match(compiled_->code, subject, text.size(), start, PCRE2_NO_UTF_CHECK,
                               scratch.data, scratch.context);
    if (rc == PCRE2_ERROR_NOMATCH) break;
    if (rc < 0) {
      throw_invalid_argument("tokenizer pre-tokenizer regex failed on the input (" +
                             pcre2_message(rc) + ")");
    }
    const PCRE2_SIZE* ovector = pcre2_get_ovector_pointer(scratch.data);
    const std::size_t begin = ovector[0], end = ovector[1];
    if (end > begin) {
      matches.emplace_back(begin, end);
      start = end;
    } else {
      // An empty match: step over one character so the scan always advances.
      if (begin >= text.size()) break;
      const std::size_t n = utf8_char_length(text, begin);
      start = begin + (n == 0 ? 1 : n);
    }
  }
  return matches;
}

}  // namespace vla::text
