// The tokenizer.json loader on small hand-written files: SentencePiece-style BPE with byte
// fallback (the Llama 2 layout), added-token options, and malformed files, which must fail with
// vla::Error (kBadFile) naming the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/text/hf_tokenizer.h"

namespace vla::text {
namespace {

using nlohmann::json;
const std::string kSpace = "\xE2\x96\x81";  // U+2581, SentencePiece's word-boundary marker

// A Llama-2-shaped tokenizer: <unk> <s> </s>, the 256 byte tokens, a few pieces and merges.
json llama_style() {
  json vocab = {{"<unk>", 0}, {"<s>", 1}, {"</s>", 2}};
  for (int b = 0; b < 256; ++b) {
    char name[8];
    std::snprintf(name, sizeof(name), "<0x%02X>", b);
    vocab[name] = 3 + b;
  }
  vocab[kSpace] = 259;
  vocab["a"] = 260;
  vocab["b"] = 261;
  vocab[kSpace + "a"] = 262;
  vocab["ab"] = 263;
  vocab[kSpace + "ab"] = 264;
  return {
      {"added_tokens",
       {{{"id", 0}, {"content", "<unk>"}, {"special", true}},
        {{"id", 1}, {"content", "<s>"}, {"special", true}},
        {{"id", 2}, {"content", "</s>"}, {"special", true}}}},
      {"normalizer",
       {{"type", "Sequence"},
        {"normalizers",
         {{{"type", "Prepend"}, {"prepend", kSpace}},
          {{"type", "Replace"}, {"pattern", {{"String", " "}}}, {"content", kSpace}}}}}},
      {"pre_tokenizer", nullptr},
      {"decoder",
       {{"type", "Sequence"},
        {"decoders",
         {{{"type", "Replace"}, {"pattern", {{"String", kSpace}}}, {"content", " "}},
          {{"type", "ByteFallback"}},
          {{"type", "Fuse"}},
          {{"type", "Strip"}, {"content", " "}, {"start", 1}, {"stop", 0}}}}}},
      {"model",
       {{"type", "BPE"},
        {"unk_token", "<unk>"},
        {"fuse_unk", true},
        {"byte_fallback", true},
        {"vocab", vocab},
        // The older "left right" spelling of merges, as Llama 2's file has it.
        {"merges", {kSpace + " a", "a b", kSpace + "a b"}}}},
  };
}

std::unique_ptr<HfTokenizer> make(const json& j) {
  return HfTokenizer::from_json(j.dump(), "test.json");
}

TEST(TokenizerJson, ByteFallbackStyleEncodesAndDecodes) {
  const auto tok = make(llama_style());
  EXPECT_EQ(tok->encode("ab ab"), (std::vector<TokenId>{264, 264}));
  EXPECT_EQ(tok->encode("a"), (std::vector<TokenId>{262}));
  EXPECT_EQ(tok->encode("ba"), (std::vector<TokenId>{259, 261, 260}));
  // "é" is not a piece: its two UTF-8 bytes become <0xC3> <0xA9>.
  EXPECT_EQ(tok->encode("\xC3\xA9"), (std::vector<TokenId>{259, 3 + 0xC3, 3 + 0xA9}));
  EXPECT_EQ(tok->decode({259, 3 + 0xC3, 3 + 0xA9}), "\xC3\xA9");
  EXPECT_EQ(tok->decode(tok->encode("ab ba a")), "ab ba a");
  EXPECT_EQ(tok->decode({1, 264}), "<s> ab");  // as the reference: Strip only trims the start
  EXPECT_EQ(tok->token_text(264), " ab");
  EXPECT_EQ(tok->token_text(3 + 'A'), "A");
  // Invalid bytes take the byte-fallback tokens and come back unchanged.
  const std::string bad =
      "a\xFF"
      "b";
  // Each valid run is its own section, so "b" gets its own prefix marker.
  EXPECT_EQ(tok->decode(tok->encode(bad)), "a\xFF b");
  EXPECT_EQ(tok->encode("\xFF")[0], 3 + 0xFF);
}

TEST(TokenizerJson, UnknownCharactersFuseIntoOneUnk) {
  json j = llama_style();
  j["model"]["byte_fallback"] = false;
  const auto tok = make(j);
  EXPECT_EQ(tok->encode("\xC3\xA9\xC3\xA9"
                        "a"),
            (std::vector<TokenId>{259, 0, 260}));
}

TEST(TokenizerJson, AddedTokenOptions) {
  json j = llama_style();
  j["added_tokens"].push_back(
      {{"id", 265}, {"content", "<act>"}, {"special", true}, {"lstrip", true}, {"rstrip", true}});
  j["added_tokens"].push_back(
      {{"id", 266}, {"content", "ab"}, {"special", false}, {"single_word", true}});
  const auto tok = make(j);
  EXPECT_EQ(tok->vocab_size(), 267u);
  // lstrip/rstrip swallow the spaces around <act>.
  EXPECT_EQ(tok->encode("a  <act>  a"), (std::vector<TokenId>{262, 265, 262}));
  // single_word: "ab" alone matches the added token, inside "aab" it does not.
  EXPECT_EQ(tok->encode("ab"), (std::vector<TokenId>{266}));
  EXPECT_NE(tok->encode("aab"), (std::vector<TokenId>{260, 266}));
  // Longest match wins where two added tokens start at the same place.
  j["added_tokens"].push_back({{"id", 267}, {"content", "<act>x"}, {"special", true}});
  EXPECT_EQ(make(j)->encode("<act>x"), (std::vector<TokenId>{267}));
}

// Expects `j` to fail to load with kBadFile and a message naming `field`.
void expect_bad_field(const json& j, const std::string& field) {
  try {
    make(j);
    ADD_FAILURE() << "loaded a tokenizer.json with a bad " << field;
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile) << e.what();
    EXPECT_NE(std::string(e.what()).find("'" + field + "'"), std::string::npos)
        << "message does not name " << field << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find("test.json"), std::string::npos) << e.what();
  }
}

TEST(TokenizerJson, MalformedFilesNameTheField) {
  json j = llama_style();
  j.erase("model");
  expect_bad_field(j, "model");

  j = llama_style();
  j["model"].erase("vocab");
  expect_bad_field(j, "model.vocab");

  j = llama_style();
  j["model"]["vocab"]["a"] = "sixty";
  expect_bad_field(j, "model.vocab.a");

  j = llama_style();
  j["model"]["vocab"]["a"] = 2000000000;  // would size a 2G-entry table
  expect_bad_field(j, "model.vocab.a");

  j = llama_style();
  j["model"]["merges"][1] = "a b c";
  expect_bad_field(j, "model.merges[1]");

  j = llama_style();
  j["model"]["merges"][2] = "zz a";
  expect_bad_field(j, "model.merges[2]");

  j = llama_style();
  j["model"]["merges"] = "not a list";
  expect_bad_field(j, "model.merges");

  j = llama_style();
  j["model"]["unk_token"] = "<nope>";
  expect_bad_field(j, "model.unk_token");

  j = llama_style();
  j["model"]["type"] = "WordPiece";
  expect_bad_field(j, "model.type");

  j = llama_style();
  j["normalizer"]["normalizers"][0]["type"] = "Precompiled";
  expect_bad_field(j, "normalizer.normalizers[0].type");

  j = llama_style();
  j["pre_tokenizer"] = {
      {"type", "Split"}, {"pattern", {{"Regex", "(unclosed"}}}, {"behavior", "Isolated"}};
  expect_bad_field(j, "pre_tokenizer.pattern.Regex");

  j = llama_style();
  j["pre_tokenizer"] = {{"type", "Split"}, {"pattern", {{"Regex", "a"}}}, {"behavior", "Sideways"}};
  expect_bad_field(j, "pre_tokenizer.behavior");

  j = llama_style();
  j["decoder"]["decoders"][3]["start"] = -2;
  expect_bad_field(j, "decoder.decoders[3].start");

  j = llama_style();
  j["added_tokens"][1].erase("id");
  expect_bad_field(j, "added_tokens[1].id");

  j = llama_style();
  j["added_tokens"][0]["content"] = 5;
  expect_bad_field(j, "added_tokens[0].content");
}

// Random byte edits of a valid file either still load or fail with vla::Error; nothing else
// escapes (no nlohmann exception, no crash), and whatever loads encodes and decodes.
TEST(TokenizerJson, MutatedFilesFailCleanly) {
  const std::string original = llama_style().dump();
  std::mt19937 rng(2024);
  int loaded = 0, rejected = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string text = original;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[at] = static_cast<char>(rng() & 0xFF);
          break;
        case 1:
          text.erase(at, 1 + rng() % 8);
          break;
        default:
          text.insert(at, 1, "{}[]\":,0-a"[rng() % 11]);
          break;
      }
    }
    try {
      const auto tok = HfTokenizer::from_json(text, "mutated.json");
      ++loaded;
      const auto ids = tok->encode("ab ba \xC3\xA9 <s>");
      (void)tok->decode(ids);
    } catch (const Error& e) {
      ++rejected;
      EXPECT_NE(std::string(e.what()).find("mutated.json"), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(loaded + rejected, 399);
}

TEST(TokenizerJson, NotJsonAndNotFound) {
  try {
    HfTokenizer::from_json("{\"model\": ", "broken.json");
    ADD_FAILURE() << "parsed truncated JSON";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile);
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos);
  }
  try {
    HfTokenizer::load(std::string(VLA_TEST_TMP_DIR) + "/does-not-exist.json");
    ADD_FAILURE() << "loaded a missing file";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kIo);
  }
  // A truncated gzip stream is a bad file, not a crash.
  const std::string gz =
      read_file(std::string(VLA_TEST_DATA_DIR) + "/text/qwen3_tokenizer.json.gz");
  const auto path = std::filesystem::path(VLA_TEST_TMP_DIR) / "truncated.json.gz";
  write_file_atomic(path, std::string_view(gz).substr(0, 1000));
  try {
    HfTokenizer::load(path);
    ADD_FAILURE() << "loaded a truncated gzip file";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile) << e.what();
  }
}

TEST(TokenizerJson, ByteLevelWithGpt2Regex) {
  // GPT-2's layout: ByteLevel pre-tokenizer with its own regex and add_prefix_space.
  json vocab = json::object();
  int id = 0;
  for (int b = 0; b < 256; ++b) {
    // Reuse the loader's alphabet through a throwaway: bytes 0x21..0x7E spell themselves.
    if (b >= 0x21 && b <= 0x7E) vocab[std::string(1, static_cast<char>(b))] = id++;
  }
  vocab["\xC4\xA0"] = id++;  // "Ġ" = space
  vocab["\xC4\xA0h"] = id++;
  const json j = {
      {"pre_tokenizer", {{"type", "ByteLevel"}, {"add_prefix_space", true}, {"use_regex", true}}},
      {"decoder", {{"type", "ByteLevel"}}},
      {"model",
       {{"type", "BPE"},
        {"vocab", vocab},
        {"merges", json::array({json::array({"\xC4\xA0", "h"})})}}}};
  const auto tok = make(j);
  const TokenId space_h = id - 1;
  EXPECT_EQ(tok->encode("hi"), (std::vector<TokenId>{space_h, *tok->token_to_id("i")}));
  EXPECT_EQ(tok->decode(tok->encode("hi there")), " hi there");
}

}  // namespace
}  // namespace vla::text
