// libsentencepiece and libtorch in one process: Debian's libsentencepiece bundles protobuf 3.14
// and libtorch loads protobuf 3.21; linked together the process aborts at start-up. The plugin
// (sentencepiece_plugin.h) keeps them apart — this suite links torch and must still tokenize.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "vla/text/sentencepiece_tokenizer.h"

namespace {

TEST(SentencePieceWithTorch, LoadsAndRoundTripsInATorchProcess) {
  // Use torch for real so its libraries (and their protobuf) are loaded and initialised.
  EXPECT_EQ(torch::ones({2, 3}).sum().item<float>(), 6.0f);
  // tiny_unigram.model: trained once by spm_train's library API on the first 400 lines of
  // instructions.txt (vocab 200, unigram, character_coverage 1.0).
  const auto tok = vla::text::SentencePieceTokenizer::load(std::string(VLA_TEST_DATA_DIR) +
                                                           "/text/tiny_unigram.model");
  EXPECT_EQ(tok->vocab_size(), 200u);
  const std::string text = "pick up the red block";
  const auto ids = tok->encode(text);
  EXPECT_FALSE(ids.empty());
  EXPECT_LT(ids.size(), text.size());  // pieces longer than one character were learned
  EXPECT_EQ(tok->decode(ids), text);
}

}  // namespace
