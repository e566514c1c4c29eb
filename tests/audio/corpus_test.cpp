#include "vla/audio/corpus.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "vla/core/error.h"

namespace vla::audio {
namespace {

bool contains(const std::vector<SoundKind>& labels, SoundKind k) {
  return std::find(labels.begin(), labels.end(), k) != labels.end();
}

bool has_pair(const SoundCorpus& corpus, const std::vector<SoundKind>& labels) {
  for (const auto& [a, b] : corpus.held_out_pairs()) {
    if (contains(labels, a) && contains(labels, b)) return true;
  }
  return false;
}

TEST(Corpus, Deterministic) {
  const SoundCorpus corpus({});
  for (std::uint64_t i = 0; i < 5; ++i) {
    const CorpusClip a = corpus.clip(CorpusSplit::kTrain, i),
                     b = corpus.clip(CorpusSplit::kTrain, i);
    EXPECT_EQ(a.clip.samples, b.clip.samples);
    EXPECT_EQ(a.labels, b.labels);
    EXPECT_EQ(a.caption, b.caption);
  }
  EXPECT_NE(corpus.clip(CorpusSplit::kTrain, 0).clip.samples,
            corpus.clip(CorpusSplit::kTrain, 1).clip.samples);
  CorpusOptions other;
  other.seed = 1;
  EXPECT_NE(SoundCorpus(other).clip(CorpusSplit::kTrain, 0).clip.samples,
            corpus.clip(CorpusSplit::kTrain, 0).clip.samples);
}

TEST(Corpus, ClipsLabelsAndCaptionsAgree) {
  const SoundCorpus corpus({});
  std::set<std::string> templates_seen;
  int silent = 0;
  for (std::uint64_t i = 0; i < 300; ++i) {
    const CorpusClip c = corpus.clip(CorpusSplit::kTrain, i);
    ASSERT_EQ(c.clip.samples.size(), 16000u);
    EXPECT_EQ(c.clip.sample_rate_hz, 16000);
    for (float v : c.clip.samples) ASSERT_TRUE(v >= -1.0f && v <= 1.0f);
    ASSERT_FALSE(c.labels.empty());
    ASSERT_LE(c.labels.size(), 3u);
    EXPECT_TRUE(std::is_sorted(c.labels.begin(), c.labels.end()));
    EXPECT_EQ(std::adjacent_find(c.labels.begin(), c.labels.end()), c.labels.end());
    if (contains(c.labels, SoundKind::kSilence)) {
      ++silent;
      EXPECT_EQ(c.labels.size(), 1u);
      EXPECT_TRUE(c.snr_db.empty());
    } else {
      EXPECT_EQ(c.snr_db.size(), c.labels.size());
    }
    EXPECT_FALSE(contains(c.labels, SoundKind::kSpeech)) << "no speech bank was given";
    for (SoundKind k : c.labels) {
      EXPECT_NE(c.caption.find(sound_phrase(k)), std::string::npos) << c.caption;
    }
    templates_seen.insert(c.caption.substr(0, 8));
  }
  EXPECT_GT(silent, 0);
  EXPECT_LT(silent, 40);
  EXPECT_EQ(static_cast<int>(templates_seen.size()), corpus_caption_templates());
}

TEST(Corpus, HeldOutPairsNeverInTrainOrHeldOutClips) {
  const SoundCorpus corpus({});
  const auto& pairs = corpus.held_out_pairs();
  ASSERT_GE(pairs.size(), 6u);
  ASSERT_LE(pairs.size(), 10u);
  for (const auto& [a, b] : pairs) {
    EXPECT_LT(a, b);
    EXPECT_NE(a, SoundKind::kSilence);
    EXPECT_NE(b, SoundKind::kSilence);
  }
  for (std::uint64_t i = 0; i < 2000; ++i) {
    // Labels only are needed: the draw is the same, the audio is the slow part, so sample a few.
    const CorpusClip c =
        corpus.clip(i < 1000 ? CorpusSplit::kTrain : CorpusSplit::kHeldOutClips, i);
    ASSERT_FALSE(has_pair(corpus, c.labels)) << "clip " << i << ": " << c.caption;
  }
  for (std::uint64_t i = 0; i < 300; ++i) {
    const CorpusClip c = corpus.clip(CorpusSplit::kHeldOutCombinations, i);
    ASSERT_TRUE(has_pair(corpus, c.labels)) << c.caption;
    EXPECT_GE(c.labels.size(), 2u);
  }
}

TEST(Corpus, HeldOutPairsDependOnTheSeedOnly) {
  CorpusOptions a, b;
  b.seed = 9;
  EXPECT_EQ(SoundCorpus(a).held_out_pairs(), SoundCorpus(a).held_out_pairs());
  EXPECT_NE(SoundCorpus(a).held_out_pairs(), SoundCorpus(b).held_out_pairs());
}

TEST(Corpus, SplitSeedsAreDisjoint) {
  const SoundCorpus corpus({});
  std::set<std::uint64_t> seen;
  for (CorpusSplit s :
       {CorpusSplit::kTrain, CorpusSplit::kHeldOutClips, CorpusSplit::kHeldOutCombinations}) {
    for (std::uint64_t i = 0; i < 200; ++i) {
      EXPECT_TRUE(seen.insert(corpus.clip(s, i).seed).second) << to_string(s) << " " << i;
    }
  }
}

TEST(Corpus, SnrWithinTheRange) {
  CorpusOptions o;
  o.max_sounds = 1;
  o.silence_fraction = 0.0;
  o.min_snr_db = 0.0;
  o.max_snr_db = 20.0;
  const SoundCorpus corpus(o);
  for (std::uint64_t i = 0; i < 60; ++i) {
    const CorpusClip c = corpus.clip(CorpusSplit::kTrain, i);
    ASSERT_EQ(c.snr_db.size(), 1u);
    EXPECT_GE(c.snr_db[0], 0.0f);
    EXPECT_LE(c.snr_db[0], 20.0f);
    // Independent check of the mixing: clip power = noise power + sound power (uncorrelated),
    // and the sound's power over the whole clip is at most its power over its active part.
    double total = 0.0;
    for (float v : c.clip.samples) total += static_cast<double>(v) * v;
    const double excess = total / c.clip.samples.size() / (c.noise_rms * c.noise_rms) - 1.0;
    EXPECT_GT(excess, -0.05) << c.caption;
    if (excess > 0.0) {
      EXPECT_LE(10.0 * std::log10(excess), c.snr_db[0] + 1.0) << c.caption;
    }
    EXPECT_GT(c.noise_rms, 0.0f);
  }
}

TEST(Corpus, ClassesAndClassIndex) {
  const SoundCorpus corpus({});
  const auto& classes = corpus.classes();
  EXPECT_EQ(classes.size(), all_sound_kinds().size() - 1);  // all less speech
  EXPECT_EQ(corpus.class_index(SoundKind::kBell), 0);
  EXPECT_EQ(corpus.class_index(classes.back()), static_cast<int>(classes.size()) - 1);
  EXPECT_EQ(classes.back(), SoundKind::kSilence);
  EXPECT_THROW(corpus.class_index(SoundKind::kSpeech), Error);
}

TEST(Corpus, RejectsBadOptions) {
  auto bad = [](auto edit) {
    CorpusOptions o;
    edit(o);
    EXPECT_THROW(SoundCorpus{o}, Error);
  };
  bad([](CorpusOptions& o) { o.clip_s = 0.0; });
  bad([](CorpusOptions& o) { o.max_sounds = 0; });
  bad([](CorpusOptions& o) { o.max_sounds = 100; });
  bad([](CorpusOptions& o) { o.silence_fraction = 1.5; });
  bad([](CorpusOptions& o) { o.min_snr_db = 10.0, o.max_snr_db = 0.0; });
  bad([](CorpusOptions& o) { o.sample_rate_hz = 100; });
  bad([](CorpusOptions& o) { o.speech_dir = "/nonexistent/speech_bank"; });
}

TEST(Corpus, CaptionsAndSplitNames) {
  EXPECT_EQ(corpus_caption({SoundKind::kBell, SoundKind::kBark}, 0),
            "The sound of a bell ringing and a dog barking.");
  EXPECT_EQ(corpus_caption({SoundKind::kBell, SoundKind::kBark, SoundKind::kKnock}, 1),
            "I can hear a bell ringing, a dog barking and a knock at the door.");
  EXPECT_EQ(corpus_caption({SoundKind::kSilence}, corpus_caption_templates()),
            corpus_caption({SoundKind::kSilence}, 0));
  EXPECT_GE(corpus_caption_templates(), 5);
  EXPECT_THROW(corpus_caption({}, 0), Error);
  for (SoundKind k : all_sound_kinds()) EXPECT_FALSE(sound_phrase(k).empty());
  for (CorpusSplit s :
       {CorpusSplit::kTrain, CorpusSplit::kHeldOutClips, CorpusSplit::kHeldOutCombinations}) {
    EXPECT_EQ(parse_corpus_split(to_string(s)), s);
  }
  EXPECT_THROW(parse_corpus_split("test"), Error);
}

}  // namespace
}  // namespace vla::audio
