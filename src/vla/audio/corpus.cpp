#include "vla/audio/corpus.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "vla/audio/resample.h"
#include "vla/audio/synth.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

constexpr int kHeldOutPairCount = 8;
// Room noise RMS is drawn in this range, then lowered if needed so that the loudest sound's
// peak stays below kMaxPeak: the SNRs stay exact and hardly anything clips.
constexpr double kMinNoiseRms = 0.003, kMaxNoiseRms = 0.03, kMaxPeak = 0.9;

std::uint64_t split_stream(CorpusSplit split) {
  // Disjoint seed streams per split: a held-out clip is never a training clip's twin.
  switch (split) {
    case CorpusSplit::kTrain:
      return 0xC0A7A1;
    case CorpusSplit::kHeldOutClips:
      return 0xC0A7B2;
    case CorpusSplit::kHeldOutCombinations:
      return 0xC0A7C3;
  }
  return 0;
}

constexpr std::array<const char*, 6> kTemplates = {
    "The sound of {}.",           "I can hear {}.",         "A sound scene featuring {}.",
    "Detected audio events: {}.", "This clip contains {}.", "Listen: {}.",
};

std::string join_phrases(const std::vector<SoundKind>& labels) {
  std::string out;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i > 0) out += i + 1 == labels.size() ? " and " : ", ";
    out += sound_phrase(labels[i]);
  }
  return out;
}

// RMS over the sound's active part: 20 ms frames within 30 dB of its loudest frame, so that a
// short knock in a long tail of zeros gets the level a listener hears, not a diluted one.
double active_rms(const std::vector<float>& x, int rate) {
  const std::size_t frame = std::max<std::size_t>(1, static_cast<std::size_t>(0.02 * rate));
  std::vector<double> energy;
  for (std::size_t s = 0; s < x.size(); s += frame) {
    double e = 0.0;
    const std::size_t end = std::min(x.size(), s + frame);
    for (std::size_t i = s; i < end; ++i) e += static_cast<double>(x[i]) * x[i];
    energy.push_back(e / static_cast<double>(end - s));
  }
  const double loudest = energy.empty() ? 0.0 : *std::max_element(energy.begin(), energy.end());
  double sum = 0.0;
  int frames = 0;
  for (double e : energy) {
    if (e >= loudest * 1e-3) {
      sum += e;
      ++frames;
    }
  }
  return frames > 0 ? std::sqrt(sum / frames) : 0.0;
}

// Places `w` in a clip of n samples: a shorter sound starts at a random offset, a longer one is
// cut to a random window that starts in its first half (so its onset is usually heard).
std::vector<float> place(const std::vector<float>& w, std::size_t n, Rng& rng) {
  std::vector<float> out(n, 0.0f);
  if (w.size() <= n) {
    const auto start = static_cast<std::size_t>(rng.uniform_int(0, n - w.size()));
    std::copy(w.begin(), w.end(), out.begin() + start);
  } else {
    const auto cut = static_cast<std::size_t>(rng.uniform_int(0, (w.size() - n) / 2));
    std::copy(w.begin() + cut, w.begin() + cut + n, out.begin());
  }
  return out;
}

}  // namespace

std::string to_string(CorpusSplit split) {
  switch (split) {
    case CorpusSplit::kTrain:
      return "train";
    case CorpusSplit::kHeldOutClips:
      return "held_out_clips";
    case CorpusSplit::kHeldOutCombinations:
      return "held_out_combinations";
  }
  throw Error(ErrorCategory::kInternal, "audio: unknown CorpusSplit");
}

CorpusSplit parse_corpus_split(const std::string& name) {
  for (CorpusSplit s :
       {CorpusSplit::kTrain, CorpusSplit::kHeldOutClips, CorpusSplit::kHeldOutCombinations}) {
    if (to_string(s) == name) return s;
  }
  throw_invalid_argument("audio: unknown corpus split '" + name +
                         "' (known: train, held_out_clips, held_out_combinations)");
}

std::string sound_phrase(SoundKind kind) {
  switch (kind) {
    case SoundKind::kBell:
      return "a bell ringing";
    case SoundKind::kPiano:
      return "a piano playing";
    case SoundKind::kBark:
      return "a dog barking";
    case SoundKind::kClap:
      return "hands clapping";
    case SoundKind::kBabble:
      return "people whispering";
    case SoundKind::kBicycleBell:
      return "a bicycle bell";
    case SoundKind::kDoorbell:
      return "a doorbell chiming";
    case SoundKind::kChurchBell:
      return "a church bell tolling";
    case SoundKind::kSpeech:
      return "someone speaking";
    case SoundKind::kKnock:
      return "a knock at the door";
    case SoundKind::kAlarm:
      return "an alarm beeping";
    case SoundKind::kSiren:
      return "a siren wailing";
    case SoundKind::kWater:
      return "running water";
    case SoundKind::kMachinery:
      return "a machine humming";
    case SoundKind::kWhistle:
      return "a whistle blowing";
    case SoundKind::kFootsteps:
      return "footsteps";
    case SoundKind::kGlass:
      return "glasses clinking";
    case SoundKind::kWind:
      return "wind blowing";
    case SoundKind::kRain:
      return "rain falling";
    case SoundKind::kTyping:
      return "someone typing on a keyboard";
    case SoundKind::kPhoneRing:
      return "a phone ringing";
    case SoundKind::kSilence:
      return "silence";
  }
  throw Error(ErrorCategory::kInternal, "audio: sound_phrase: unknown SoundKind");
}

int corpus_caption_templates() {
  return static_cast<int>(kTemplates.size());
}

std::string corpus_caption(const std::vector<SoundKind>& labels, int template_index) {
  if (labels.empty()) throw_invalid_argument("audio::corpus_caption: no labels");
  const int n = corpus_caption_templates();
  std::string text = kTemplates[((template_index % n) + n) % n];
  const auto at = text.find("{}");
  return text.replace(at, 2, join_phrases(labels));
}

SoundCorpus::SoundCorpus(CorpusOptions options) : options_(std::move(options)) {
  const CorpusOptions& o = options_;
  if (!(o.clip_s > 0.0 && o.clip_s <= 30.0)) {
    throw_invalid_argument("audio::SoundCorpus: clip_s must be in (0, 30]");
  }
  if (o.sample_rate_hz < 4000 || o.sample_rate_hz > 192000) {
    throw_invalid_argument("audio::SoundCorpus: sample_rate_hz must be in 4000..192000");
  }
  if (!(o.silence_fraction >= 0.0 && o.silence_fraction <= 1.0)) {
    throw_invalid_argument("audio::SoundCorpus: silence_fraction must be in [0, 1]");
  }
  if (!std::isfinite(o.min_snr_db) || !std::isfinite(o.max_snr_db) || o.min_snr_db > o.max_snr_db) {
    throw_invalid_argument("audio::SoundCorpus: need finite min_snr_db <= max_snr_db");
  }
  if (!o.speech_dir.empty()) {
    auto bank = load_speech_bank(o.speech_dir);
    for (auto& c : bank.clips) c.audio = resample(c.audio, o.sample_rate_hz);
    speech_ = std::make_shared<const SpeechBank>(std::move(bank));
  }
  for (SoundKind k : all_sound_kinds()) {
    if (k == SoundKind::kSpeech && !speech_) continue;
    classes_.push_back(k);
    if (k != SoundKind::kSilence) sounding_.push_back(k);
  }
  if (o.max_sounds < 1 || o.max_sounds > static_cast<int>(sounding_.size())) {
    throw_invalid_argument("audio::SoundCorpus: max_sounds must be in 1.." +
                           std::to_string(sounding_.size()));
  }
  // Held-out pairs come from the corpus seed only and never involve speech, so a corpus with
  // and without a speech bank holds out the same combinations.
  std::vector<SoundKind> pool;
  for (SoundKind k : sounding_) {
    if (k != SoundKind::kSpeech) pool.push_back(k);
  }
  Rng rng(mix_seed(o.seed, 0x4E1D0));
  while (static_cast<int>(held_out_.size()) < kHeldOutPairCount) {
    SoundKind a = pool[rng.uniform_int(0, pool.size() - 1)];
    SoundKind b = pool[rng.uniform_int(0, pool.size() - 1)];
    if (a == b) continue;
    if (b < a) std::swap(a, b);
    if (std::find(held_out_.begin(), held_out_.end(), std::make_pair(a, b)) == held_out_.end()) {
      held_out_.emplace_back(a, b);
    }
  }
  std::sort(held_out_.begin(), held_out_.end());
}

int SoundCorpus::class_index(SoundKind kind) const {
  const auto it = std::find(classes_.begin(), classes_.end(), kind);
  if (it == classes_.end()) {
    throw_invalid_argument("audio::SoundCorpus: class '" + to_string(kind) +
                           "' is not in this corpus" +
                           (kind == SoundKind::kSpeech ? " (no speech bank: speech_dir)" : ""));
  }
  return static_cast<int>(it - classes_.begin());
}

bool SoundCorpus::has_held_out_pair(const std::vector<SoundKind>& labels) const {
  for (const auto& [a, b] : held_out_) {
    if (std::find(labels.begin(), labels.end(), a) != labels.end() &&
        std::find(labels.begin(), labels.end(), b) != labels.end()) {
      return true;
    }
  }
  return false;
}

std::vector<SoundKind> SoundCorpus::draw_labels(CorpusSplit split, Rng& rng) const {
  std::vector<SoundKind> labels;
  auto add_distinct = [&](std::size_t count) {
    while (labels.size() < count) {
      const SoundKind k = sounding_[rng.uniform_int(0, sounding_.size() - 1)];
      if (std::find(labels.begin(), labels.end(), k) == labels.end()) labels.push_back(k);
    }
  };
  if (split == CorpusSplit::kHeldOutCombinations) {
    const auto& [a, b] = held_out_[rng.uniform_int(0, held_out_.size() - 1)];
    labels = {a, b};
    if (options_.max_sounds >= 3 && rng.bernoulli(0.5)) add_distinct(3);
  } else if (rng.bernoulli(options_.silence_fraction)) {
    labels = {SoundKind::kSilence};
  } else {
    const auto count = static_cast<std::size_t>(rng.uniform_int(1, options_.max_sounds));
    // Redraw until no held-out pair is inside: those combinations are only in their own split.
    do {
      labels.clear();
      add_distinct(count);
    } while (has_held_out_pair(labels));
  }
  std::sort(labels.begin(), labels.end());
  return labels;
}

std::vector<float> SoundCorpus::sound(SoundKind kind, std::uint64_t seed) const {
  if (kind != SoundKind::kSpeech) return synthesize(kind, seed, options_.sample_rate_hz);
  // A random utterance of the bank; place() then picks the segment that fits the clip.
  Rng rng(mix_seed(seed, 0x5EEC));
  return speech_->clips[rng.uniform_int(0, speech_->clips.size() - 1)].audio.samples;
}

CorpusClip SoundCorpus::clip(CorpusSplit split, std::uint64_t index) const {
  CorpusClip out;
  out.seed = mix_seed(mix_seed(options_.seed, split_stream(split)), index);
  Rng rng(out.seed);
  out.labels = draw_labels(split, rng);
  const int rate = options_.sample_rate_hz;
  const auto n = static_cast<std::size_t>(std::llround(options_.clip_s * rate));

  // Each sound placed and scaled for its SNR over unit-RMS noise; the noise level comes after.
  std::vector<std::vector<float>> tracks;
  double loudest_peak = 0.0;
  for (SoundKind kind : out.labels) {
    if (kind == SoundKind::kSilence) continue;
    std::vector<float> track = place(sound(kind, rng.next_u64()), n, rng);
    const double snr = rng.uniform(options_.min_snr_db, options_.max_snr_db);
    const double rms = active_rms(track, rate);
    const double gain = rms > 0.0 ? std::pow(10.0, snr / 20.0) / rms : 0.0;
    float peak = 0.0f;
    for (float& v : track) {
      v = static_cast<float>(v * gain);
      peak = std::max(peak, std::abs(v));
    }
    loudest_peak = std::max(loudest_peak, static_cast<double>(peak));
    out.snr_db.push_back(static_cast<float>(snr));
    tracks.push_back(std::move(track));
  }
  double level = rng.uniform(kMinNoiseRms, kMaxNoiseRms);
  if (loudest_peak * level > kMaxPeak) level = kMaxPeak / loudest_peak;
  out.clip.sample_rate_hz = rate;
  out.clip.samples = room_noise_segment(rng.next_u64(), 0, n, static_cast<float>(level));
  double noise_energy = 0.0;
  for (float v : out.clip.samples) noise_energy += static_cast<double>(v) * v;
  const double noise_rms = n > 0 ? std::sqrt(noise_energy / n) : 0.0;
  out.noise_rms = static_cast<float>(noise_rms);
  // Scale by the noise's measured RMS (not its nominal level) so the SNRs hold exactly.
  for (const auto& track : tracks) {
    for (std::size_t i = 0; i < n; ++i) {
      out.clip.samples[i] += static_cast<float>(track[i] * noise_rms);
    }
  }
  for (float& v : out.clip.samples) v = std::clamp(v, -1.0f, 1.0f);
  out.caption = corpus_caption(
      out.labels, static_cast<int>(rng.uniform_int(0, corpus_caption_templates() - 1)));
  return out;
}

}  // namespace vla::audio
