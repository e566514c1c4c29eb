#include "vla/audio/sound.h"

#include <gtest/gtest.h>

#include "vla/core/error.h"

namespace vla::audio {
namespace {

TEST(Sound, NamesRoundTrip) {
  for (SoundKind k : {SoundKind::kBell, SoundKind::kPiano, SoundKind::kBark, SoundKind::kClap,
                      SoundKind::kBabble}) {
    EXPECT_EQ(parse_sound_kind(to_string(k)), k);
  }
  EXPECT_EQ(to_string(SoundKind::kBabble), "babble");
}

TEST(Sound, UnknownNameListsTheKnownOnes) {
  try {
    parse_sound_kind("gong");
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kInvalidArgument);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("gong"), std::string::npos);
    EXPECT_NE(msg.find("bell, piano, bark, clap, babble"), std::string::npos) << msg;
  }
}

TEST(Sound, OnlyTheBellIsNotADistractor) {
  EXPECT_FALSE(is_distractor(SoundKind::kBell));
  EXPECT_TRUE(is_distractor(SoundKind::kPiano));
  EXPECT_TRUE(is_distractor(SoundKind::kBark));
  EXPECT_TRUE(is_distractor(SoundKind::kClap));
  EXPECT_TRUE(is_distractor(SoundKind::kBabble));
}

}  // namespace
}  // namespace vla::audio
