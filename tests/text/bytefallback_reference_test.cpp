// Byte-exact agreement on a SentencePiece-style BPE with byte fallback (the Llama 2 layout:
// Prepend/Replace normalizer, no pre-tokenizer, "<0xNN>" tokens, ByteFallback/Fuse/Strip
// decoder). Its small vocabulary was learned from the instruction corpus by
// scripts/make_tokenizer_fixtures, and the reference ids come from the JavaScript tokenizer
// of @lenml/tokenizers given the same file.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "vla/core/file_io.h"
#include "vla/text/hf_tokenizer.h"

namespace vla::text {
namespace {

const std::string kDataDir = std::string(VLA_TEST_DATA_DIR) + "/text/";

TEST(ByteFallbackReference, EncodeAndDecodeMatchExactly) {
  const auto tok = HfTokenizer::load(kDataDir + "bytefallback_tokenizer.json");
  const auto reference = nlohmann::json::parse(read_file(kDataDir + "bytefallback_reference.json"));
  ASSERT_GE(reference.size(), 200u);
  std::size_t with_byte_tokens = 0, mismatches = 0, bom_divergences = 0;
  for (const auto& record : reference) {
    const std::string text = record["text"];
    const auto expected = record["ids"].get<std::vector<TokenId>>();
    const auto ids = tok->encode(text);
    if (ids != expected) {
      ++mismatches;
      ADD_FAILURE() << "text: " << nlohmann::json(text).dump()
                    << "\n  expected: " << nlohmann::json(expected).dump()
                    << "\n  got:      " << nlohmann::json(ids).dump();
    }
    std::string decoded = record["decoded"];
    // The reference decodes byte tokens with JavaScript's TextDecoder, which drops a leading
    // byte order mark; the Hugging Face library (and we) keep it.
    if (text.rfind("\xEF\xBB\xBF", 0) == 0 && decoded.rfind("\xEF\xBB\xBF", 0) != 0) {
      decoded.insert(0, "\xEF\xBB\xBF");
      ++bom_divergences;
    }
    EXPECT_EQ(tok->decode(expected), decoded) << nlohmann::json(text).dump();
    for (TokenId id : expected) {
      if (id >= 3 && id < 259) {
        ++with_byte_tokens;
        break;
      }
    }
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(bom_divergences, 1u);
  // The fixture exercises byte fallback in earnest (CJK, emoji, accents are not pieces).
  EXPECT_GE(with_byte_tokens, 50u);
}

}  // namespace
}  // namespace vla::text
