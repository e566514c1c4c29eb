// SentencePieceTokenizer against the library itself: models are trained at test time on the
// project's instruction corpus with SentencePieceTrainer, into the suite's temp dir.
#include "vla/text/sentencepiece_tokenizer.h"

#include <gtest/gtest.h>
#include <sentencepiece_processor.h>
#include <sentencepiece_trainer.h>
#include <unistd.h>

#include <filesystem>
#include <random>
#include <sstream>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/text/hf_tokenizer.h"
#include "vla/text/load_tokenizer.h"
#include "vla/text/utf8.h"

namespace vla::text {
namespace {

namespace fs = std::filesystem;
const std::string kCorpus = std::string(VLA_TEST_DATA_DIR) + "/text/instructions.txt";

// Trains a model with `extra` trainer flags and returns the path of its .model file.
fs::path train(const std::string& name, int vocab_size, const std::string& extra) {
  // One directory per process: CTest runs each case in its own process, in parallel, and two
  // trainers writing the same .model file let one test read the other's half-written model.
  const fs::path dir = fs::path(VLA_TEST_TMP_DIR) / ("sentencepiece-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path prefix = dir / name;
  const auto status = sentencepiece::SentencePieceTrainer::Train(
      "--input=" + kCorpus + " --model_prefix=" + prefix.string() +
      " --vocab_size=" + std::to_string(vocab_size) + " --num_threads=1 --minloglevel=2 " + extra);
  EXPECT_TRUE(status.ok()) << status.ToString();
  return prefix.string() + ".model";
}

std::vector<std::string> sample_texts() {
  std::istringstream in(read_file(kCorpus));
  std::vector<std::string> lines;
  int i = 0;
  for (std::string line; std::getline(in, line); ++i) {
    if (i % 25 == 0 || i > 1495) lines.push_back(line);  // a spread, and the multilingual tail
  }
  lines.push_back("Unseen words: xylophone zebra quixotic");
  return lines;
}

class SentencePiece : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    bpe_path_ = new fs::path(train("bpe", 400, "--model_type=bpe"));
    // Identity normalization + byte fallback: nothing is lost, so decode(encode(x)) == x.
    exact_path_ =
        new fs::path(train("exact", 500,
                           "--model_type=bpe --byte_fallback=true "
                           "--normalization_rule_name=identity --remove_extra_whitespaces=false "
                           "--split_digits=true --allow_whitespace_only_pieces=true"));
  }
  static void TearDownTestSuite() {
    delete bpe_path_;
    delete exact_path_;
  }
  static fs::path* bpe_path_;
  static fs::path* exact_path_;
};
fs::path* SentencePiece::bpe_path_ = nullptr;
fs::path* SentencePiece::exact_path_ = nullptr;

TEST_F(SentencePiece, IdsAgreeWithTheLibrary) {
  for (const fs::path* path : {bpe_path_, exact_path_}) {
    const auto tok = SentencePieceTokenizer::load(*path);
    sentencepiece::SentencePieceProcessor reference;
    ASSERT_TRUE(reference.Load(path->string()).ok());
    EXPECT_EQ(tok->vocab_size(), static_cast<std::size_t>(reference.GetPieceSize()));
    for (const auto& text : sample_texts()) {
      std::vector<int> expected;
      ASSERT_TRUE(reference.Encode(text, &expected).ok());
      EXPECT_EQ(tok->encode(text), expected) << text;
      std::string decoded;
      ASSERT_TRUE(reference.Decode(expected, &decoded).ok());
      EXPECT_EQ(tok->decode(expected), decoded) << text;
    }
  }
}

TEST_F(SentencePiece, DefaultModelRoundTripsNormalizedText) {
  // Characters below the default character_coverage (the multilingual tail) become <unk>, so
  // only the English corpus lines, all covered and already normalized, must come back exactly.
  const auto tok = SentencePieceTokenizer::load(*bpe_path_);
  const auto texts = sample_texts();
  for (std::size_t i = 0; i < texts.size(); ++i) {
    if (i * 25 >= 1500) break;
    EXPECT_EQ(tok->decode(tok->encode(texts[i])), texts[i]);
  }
}

TEST_F(SentencePiece, ByteFallbackModelRoundTripsAnyUtf8) {
  const auto tok = SentencePieceTokenizer::load(*exact_path_);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    std::string text;
    const int n = 1 + static_cast<int>(rng() % 30);
    for (int i = 0; i < n; ++i) {
      char32_t cp = rng() % 2 ? static_cast<char32_t>(0x20 + rng() % 0x5F)
                              : static_cast<char32_t>(rng() % 0x30000);
      if ((cp >= 0xD800 && cp <= 0xDFFF) || cp == 0) cp = 'y';
      utf8_append(text, cp);
    }
    EXPECT_EQ(tok->decode(tok->encode(text)), text);
  }
  // Whitespace runs, tabs and newlines survive the identity normalizer.
  const std::string spaced = "  two  spaces\tand\ttabs\nnew line  ";
  EXPECT_EQ(tok->decode(tok->encode(spaced)), spaced);
}

TEST_F(SentencePiece, ControlPiecesAreParsedOnRequest) {
  const auto tok = SentencePieceTokenizer::load(*bpe_path_);
  const auto bos = tok->token_to_id("<s>");
  const auto eos = tok->token_to_id("</s>");
  ASSERT_TRUE(bos && eos);
  const auto ids = tok->encode("<s>Move forward.</s>");
  ASSERT_GE(ids.size(), 3u);
  EXPECT_EQ(ids.front(), *bos);
  EXPECT_EQ(ids.back(), *eos);
  EXPECT_EQ(tok->decode(ids), "<s>Move forward.</s>");
  const auto literal = tok->encode("<s>", /*parse_special=*/false);
  EXPECT_TRUE(std::find(literal.begin(), literal.end(), *bos) == literal.end());
  EXPECT_EQ(tok->token_text(*bos), "<s>");
}

TEST_F(SentencePiece, TokenTextAndLookup) {
  const auto tok = SentencePieceTokenizer::load(*exact_path_);
  const auto the = tok->token_to_id("\xE2\x96\x81the");
  ASSERT_TRUE(the.has_value());
  EXPECT_EQ(tok->token_text(*the), " the");
  const auto byte_a = tok->token_to_id("<0x41>");
  ASSERT_TRUE(byte_a.has_value());
  EXPECT_EQ(tok->token_text(*byte_a), "A");
  EXPECT_FALSE(tok->token_to_id("definitely-not-a-piece").has_value());
  EXPECT_THROW(tok->decode({static_cast<TokenId>(tok->vocab_size())}), Error);
  EXPECT_THROW(tok->token_text(-1), Error);
}

TEST_F(SentencePiece, EdgeInputs) {
  const auto tok = SentencePieceTokenizer::load(*exact_path_);
  EXPECT_TRUE(tok->encode("").empty());
  EXPECT_EQ(tok->decode({}), "");
  // Invalid UTF-8: the library's normalizer replaces each bad byte by U+FFFD.
  const auto ids = tok->encode("ok\xFFok");
  EXPECT_EQ(tok->decode(ids), "ok\xEF\xBF\xBDok");
  std::string big;
  // The library encodes one long sentence slowly (seconds per MB), so 128 KiB here.
  while (big.size() < (1u << 17)) big += "Pick up the red block. ";
  EXPECT_EQ(tok->decode(tok->encode(big)), big);
}

TEST(SentencePieceLoad, BadFilesAreReported) {
  try {
    SentencePieceTokenizer::from_serialized("this is not a model proto", "junk.model");
    ADD_FAILURE() << "loaded junk";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile);
    EXPECT_NE(std::string(e.what()).find("junk.model"), std::string::npos);
  }
  EXPECT_THROW(SentencePieceTokenizer::load(fs::path(VLA_TEST_TMP_DIR) / "missing.model"), Error);
}

}  // namespace
}  // namespace vla::text

namespace vla::text {
namespace {

TEST_F(SentencePiece, LoadTokenizerPicksTheFormatByContents) {
  const auto sp = load_tokenizer(*exact_path_);
  EXPECT_NE(dynamic_cast<SentencePieceTokenizer*>(sp.get()), nullptr);
  const auto hf =
      load_tokenizer(std::string(VLA_TEST_DATA_DIR) + "/text/bytefallback_tokenizer.json");
  EXPECT_NE(dynamic_cast<HfTokenizer*>(hf.get()), nullptr);
  const auto junk = fs::path(VLA_TEST_TMP_DIR) / "junk.bin";
  write_file_atomic(junk, "\x01\x02 not a tokenizer");
  try {
    load_tokenizer(junk);
    ADD_FAILURE() << "loaded junk";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile);
    EXPECT_NE(std::string(e.what()).find("junk.bin"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vla::text
