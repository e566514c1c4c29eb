// The BPE trainer: train on the instruction corpus -> tokenizer.json -> HfTokenizer reads it
// back and encodes consistently; decode(encode(x)) == x for arbitrary text.
#include "vla/text/bpe_trainer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <sstream>

#include "round_trip.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/text/hf_tokenizer.h"

namespace vla::text {
namespace {

std::vector<std::string> corpus_lines() {
  std::istringstream in(read_file(std::string(VLA_TEST_DATA_DIR) + "/text/instructions.txt"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

BpeTrainerConfig small_config() {
  BpeTrainerConfig config;
  config.vocab_size = 420;
  config.special_tokens = {"<|endoftext|>", "<|im_start|>", "<|im_end|>"};
  return config;
}

class BpeTrainer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    json_ = new std::string(train_bpe_tokenizer_json(corpus_lines(), small_config()));
    tokenizer_ = HfTokenizer::from_json(*json_, "trained.json").release();
  }
  static void TearDownTestSuite() {
    delete tokenizer_;
    delete json_;
  }
  static std::string* json_;
  static HfTokenizer* tokenizer_;
};
std::string* BpeTrainer::json_ = nullptr;
HfTokenizer* BpeTrainer::tokenizer_ = nullptr;

TEST_F(BpeTrainer, ReachesTheTargetVocabulary) {
  EXPECT_EQ(tokenizer_->vocab_size(), 420u);
  EXPECT_EQ(tokenizer_->token_to_id("<|endoftext|>"), 0);
  EXPECT_EQ(tokenizer_->token_to_id("<|im_end|>"), 2);
  // Frequent corpus words become single tokens ("Ġ" is the byte-level space).
  EXPECT_TRUE(tokenizer_
                  ->token_to_id("\xC4\xA0"
                                "the")
                  .has_value());
  EXPECT_EQ(tokenizer_->encode(" the").size(), 1u);
  EXPECT_LT(tokenizer_->encode("Pick up the red block on the table.").size(), 12u);
}

TEST_F(BpeTrainer, SaveLoadGivesTheSameIds) {
  const auto path = std::filesystem::path(VLA_TEST_TMP_DIR) / "trained_tokenizer.json";
  train_bpe_tokenizer(corpus_lines(), small_config(), path);
  EXPECT_EQ(read_file(path), *json_) << "training is not deterministic";
  const auto loaded = HfTokenizer::load(path);
  for (const auto& line : corpus_lines()) EXPECT_EQ(loaded->encode(line), tokenizer_->encode(line));
}

TEST_F(BpeTrainer, SpecialTokensAreMatched) {
  const auto ids = tokenizer_->encode("<|im_start|>Move forward.<|im_end|>");
  ASSERT_GE(ids.size(), 3u);
  EXPECT_EQ(ids.front(), 1);
  EXPECT_EQ(ids.back(), 2);
}

TEST_F(BpeTrainer, RoundTripsArbitraryText) {
  std::mt19937 rng(99);
  // Random code points from every plane (surrogates excluded), then random raw bytes.
  for (int trial = 0; trial < 300; ++trial) {
    std::string text;
    const int n = static_cast<int>(rng() % 40);
    for (int i = 0; i < n; ++i) {
      char32_t cp = rng() % 3 == 0 ? static_cast<char32_t>(rng() % 0x80)
                                   : static_cast<char32_t>(rng() % 0x110000);
      if (cp >= 0xD800 && cp <= 0xDFFF) cp = 'x';
      utf8_append(text, cp);
    }
    EXPECT_EQ(tokenizer_->decode(tokenizer_->encode(text)), nfc_round_trip(text));
  }
  for (int trial = 0; trial < 100; ++trial) {
    std::string bytes(rng() % 50, '\0');
    for (auto& c : bytes) c = static_cast<char>(rng() & 0xFF);
    const std::string text = "Move " + bytes + " forward";
    EXPECT_EQ(tokenizer_->decode(tokenizer_->encode(text)), nfc_round_trip(text));
  }
}

TEST(BpeTrainerConfig, RejectsBadSettings) {
  BpeTrainerConfig config;
  config.vocab_size = 100;
  EXPECT_THROW(config.validate(), Error);
  config = BpeTrainerConfig();
  config.special_tokens = {"<a>", "<a>"};
  EXPECT_THROW(config.validate(), Error);
  config = BpeTrainerConfig();
  config.split_pattern = "(";
  EXPECT_THROW(config.validate(), Error);
  // A corpus too small for the target stops when no pair repeats (min_frequency 2).
  config = small_config();
  config.vocab_size = 100000;
  EXPECT_LT(HfTokenizer::from_json(train_bpe_tokenizer_json(corpus_lines(), config))->vocab_size(),
            100000u);
  // An empty corpus still gives a usable byte-level tokenizer.
  const auto tok = HfTokenizer::from_json(train_bpe_tokenizer_json({}, BpeTrainerConfig()));
  EXPECT_EQ(tok->vocab_size(), 256u);
  EXPECT_EQ(tok->decode(tok->encode("any text \xF0\x9F\xA4\x96")), "any text \xF0\x9F\xA4\x96");
}

}  // namespace
}  // namespace vla::text
