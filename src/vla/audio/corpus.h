// The sound corpus for audio-text alignment (seed 003 §3.2.1: AudioSet's role, made here): 1 s
// clips that mix one to three sound classes over room noise at varied signal-to-noise ratios,
// each with its labels and a caption written from one of several templates ("The sound of a
// dog barking and a door knock.").
//
// Contract: clip(split, index) is a pure function of (options, split, index): the same
// arguments give the same samples bit for bit, on any thread. Splits:
//   kTrain               — clips whose label set is not a held-out combination;
//   kHeldOutClips        — other clip seeds, label sets drawn like kTrain's (a clip never seen);
//   kHeldOutCombinations — only label sets that are held-out combinations (held_out_pairs():
//                          pairs of classes that never sound together in kTrain or
//                          kHeldOutClips).
// The speech class needs rendered speech (speech_bank.h); without a bank (options.speech_dir
// empty) the corpus leaves speech out of classes(). Throws vla::Error
// (kInvalidArgument) for options out of range.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "vla/audio/sound.h"
#include "vla/audio/speech_bank.h"
#include "vla/core/observation.h"
#include "vla/core/rng.h"

namespace vla::audio {

enum class CorpusSplit { kTrain, kHeldOutClips, kHeldOutCombinations };
std::string to_string(CorpusSplit split);  // "train", "held_out_clips", "held_out_combinations"
CorpusSplit parse_corpus_split(const std::string&);  // inverse; throws listing the names

struct CorpusOptions {
  double clip_s = 1.0;  // the policy's ring buffer length
  int sample_rate_hz = kSampleRate;
  int max_sounds = 3;              // classes mixed in one clip: 1..max_sounds (silence: none)
  double silence_fraction = 0.04;  // clips with room noise only, labelled "silence"
  double min_snr_db = -5.0, max_snr_db = 25.0;  // each sound's level over the room noise
  std::string speech_dir;  // a speech bank (speech_bank.h); empty = no speech class
  std::uint64_t seed = 0;  // the corpus; clips derive from (seed, split, index)
};

struct CorpusClip {
  AudioClip clip;                 // clip_s seconds at sample_rate_hz
  std::vector<SoundKind> labels;  // sorted, unique; {kSilence} for a silent clip
  std::string caption;            // one template, chosen by the clip seed
  std::uint64_t seed = 0;
  std::vector<float> snr_db;  // per label, in labels' order (empty for silence)
  float noise_rms = 0.0f;     // the room noise's RMS in this clip
};

class SoundCorpus {
 public:
  explicit SoundCorpus(CorpusOptions options);

  CorpusClip clip(CorpusSplit split, std::uint64_t index) const;

  // The classes this corpus draws from (every SoundKind, less speech without a bank), in
  // SoundKind order; class_index() is a kind's position here (the classifier's output index).
  const std::vector<SoundKind>& classes() const { return classes_; }
  int class_index(SoundKind kind) const;  // throws kInvalidArgument for a kind not in classes()
  const std::vector<std::pair<SoundKind, SoundKind>>& held_out_pairs() const { return held_out_; }
  const CorpusOptions& options() const { return options_; }

 private:
  CorpusOptions options_;
  std::vector<SoundKind> classes_;
  std::vector<std::pair<SoundKind, SoundKind>> held_out_;
  std::vector<SoundKind> sounding_;           // classes() less silence: what a clip mixes
  std::shared_ptr<const SpeechBank> speech_;  // loaded once, shared by copies (read-only)

  std::vector<SoundKind> draw_labels(CorpusSplit split, Rng& rng) const;
  bool has_held_out_pair(const std::vector<SoundKind>& labels) const;
  std::vector<float> sound(SoundKind kind, std::uint64_t seed) const;
};

// A caption for `labels` in template `template_index` (mod the template count), e.g.
// "The sound of a bell ringing and a dog barking." Every template names every label with its
// phrase (sound_phrase(kind): "a bell ringing", "a dog barking", ...).
std::string corpus_caption(const std::vector<SoundKind>& labels, int template_index);
int corpus_caption_templates();  // how many templates exist (>= 4)
std::string sound_phrase(SoundKind kind);

}  // namespace vla::audio
