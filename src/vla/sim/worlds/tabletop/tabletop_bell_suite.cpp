#include "vla/sim/worlds/tabletop/tabletop_bell_suite.h"

#include <algorithm>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/sound_kinds.h"
#include "vla/sim/worlds/tabletop/name_stream.h"
#include "vla/sim/worlds/tabletop/tabletop_held_out_combinations.h"
#include "vla/sim/worlds/tabletop/tabletop_options.h"
#include "vla/sim/worlds/tabletop/tabletop_task_source.h"

#if VLA_SIM_HAS_AUDIO
#include "vla/audio/bell_task.h"
#include "vla/audio/sound.h"
#endif

namespace vla::sim::tabletop {

#if VLA_SIM_HAS_AUDIO
namespace {

constexpr const char* kFamily = "bell";
// About 1/9 of the seeds' plans are of the rarest plain category (silence), so this bound is
// never reached in practice.
constexpr std::uint64_t kMaxBellSeedTries = 100000;

std::size_t distractor_count(const audio::BellEpisodePlan& plan) {
  return static_cast<std::size_t>(
      std::count_if(plan.events.begin(), plan.events.end(),
                    [](const audio::SoundEvent& e) { return audio::is_distractor(e.kind); }));
}

// A plain category's rule over plan_bell_episode's plans.
struct PlainCategory {
  const char* name;
  const char* text;
  bool positive;
  bool with_distractors;
};

const std::vector<PlainCategory>& plain_categories() {
  static const std::vector<PlainCategory> c = {
      {"positive", "the bell alone at a random onset", true, false},
      {"positive_distractors", "the bell with distractors of mixed kinds", true, true},
      {"silence", "no bell, room noise only", false, false},
      {"distractors", "no bell, distractors of mixed kinds", false, true},
  };
  return c;
}

std::vector<SoundCue> cues(const std::vector<audio::SoundEvent>& events) {
  std::vector<SoundCue> out;
  for (const audio::SoundEvent& e : events) {
    out.push_back({audio::to_string(e.kind), e.start_s, e.seed, static_cast<double>(e.gain)});
  }
  return out;
}

SuiteEpisode make_episode(const std::string& category, std::uint64_t seed,
                          std::vector<SoundCue> sounds, int graspables) {
  SuiteEpisode e;
  e.template_id = category + "/" + kFamily + "#0";
  e.category = category;
  e.seed = seed;
  e.task.target = kFamily;
  e.instruction =
      make_task(episode_scene(seed, kFamily, graspables), kFamily, seed, false).instruction;
  for (const SoundCue& c : sounds) {
    if (c.kind == audio::to_string(audio::SoundKind::kBell) &&
        (e.cue_s < 0 || c.start_s < e.cue_s)) {
      e.cue_s = c.start_s;
    }
  }
  e.task.sounds = std::move(sounds);
  return e;
}

void add_plain(BenchmarkSuite& suite, const PlainCategory& c, std::uint64_t stream, int count,
               double episode_s, int graspables) {
  int found = 0;
  for (std::uint64_t i = 0; found < count; ++i) {
    if (i >= kMaxBellSeedTries) {
      throw Error(ErrorCategory::kInternal, std::string("bell suite: no seeds for ") + c.name);
    }
    const std::uint64_t seed = mix_seed(stream, i);
    const audio::BellEpisodePlan plan = audio::plan_bell_episode(seed, episode_s);
    if (plan.positive != c.positive || (distractor_count(plan) > 0) != c.with_distractors) {
      continue;
    }
    suite.episodes.push_back(make_episode(c.name, seed, cues(plan.events), graspables));
    ++found;
  }
}

// One distractor kind only, 1..3 times, louder than the recorder's distractors (0.3..0.9),
// anywhere a whole second of it can still be heard before the end.
void add_adversarial(BenchmarkSuite& suite, audio::SoundKind kind, const std::string& category,
                     std::uint64_t stream, int count, double episode_s, int graspables) {
  for (int i = 0; i < count; ++i) {
    const std::uint64_t seed = mix_seed(stream, static_cast<std::uint64_t>(i));
    Rng rng(mix_seed(seed, 0x61647673));  // "advs"
    const auto n = static_cast<int>(rng.uniform_int(1, 3));
    std::vector<audio::SoundEvent> events;
    for (int k = 0; k < n; ++k) {
      events.push_back({kind, rng.uniform(0.3, std::max(0.4, episode_s - 1.0)), rng.next_u64(),
                        static_cast<float>(rng.uniform(0.3, 0.9))});
    }
    std::sort(events.begin(), events.end(),
              [](const auto& a, const auto& b) { return a.start_s < b.start_s; });
    suite.episodes.push_back(make_episode(category, seed, cues(events), graspables));
  }
}

}  // namespace

bool bell_suite_available() {
  return true;
}

BenchmarkSuite bell_suite(const SuiteRequest& request) {
  if (request.episodes_per_template < 1 || request.episodes_per_class < 0) {
    throw_invalid_argument(
        "bell suite: episodes (per plain category) must be >= 1 and episodes_per_class >= 0");
  }
  EnvOptions options;
  options.settings = request.settings;
  const TabletopConfig config = tabletop_config(options);
  const double episode_s = config.bell_episode_s;
  BenchmarkSuite suite;
  suite.name = kBellSuite;
  suite.description =
      "seed 003's bell cue in closed loop: do the bell task after the bell, keep still without "
      "one — through silence, mixed distractors and each distractor kind alone";
  suite.cued = true;
  const std::uint64_t base = mix_seed(request.seed, 0x62656C6C73756974ULL);  // "bellsuit"
  auto add_template = [&](const std::string& category, const std::string& text) {
    suite.categories.push_back(category);
    SuiteTemplate t;
    t.id = category + "/" + kFamily + "#0";
    t.category = category;
    t.family = kFamily;
    t.text = text;
    suite.templates.push_back(t);
    return mix_seed(base, name_stream(category));
  };
  for (const PlainCategory& c : plain_categories()) {
    add_plain(suite, c, add_template(c.name, c.text), request.episodes_per_template, episode_s,
              config.graspables);
  }
  if (request.episodes_per_class == 0) return suite;
  std::vector<audio::SoundKind> adversarial;
  for (const std::string& name : playable_sounds().distractors) {
    adversarial.push_back(audio::parse_sound_kind(name));
  }
  // Speech is not synthesised: its utterances come from the env's speech bank.
  const std::string speech = audio::to_string(audio::SoundKind::kSpeech);
  if (!request.speech_bank.empty()) {
    adversarial.push_back(audio::SoundKind::kSpeech);
  } else {
    suite.notes.push_back("adversarial_" + speech +
                          " left out: no speech bank (give one with --speech-bank DIR; `vla "
                          "sounds --speech 20 --out DIR` writes DIR/speech_bank)");
  }
  for (const audio::SoundKind kind : adversarial) {
    const std::string category = "adversarial_" + audio::to_string(kind);
    const std::string text = kind == audio::SoundKind::kSpeech
                                 ? "no bell: spoken utterances of the speech bank only, 1..3 times"
                                 : "no bell: " + audio::to_string(kind) + " only, 1..3 times";
    const std::uint64_t stream = add_template(category, text);
    add_adversarial(suite, kind, category, stream, request.episodes_per_class, episode_s,
                    config.graspables);
  }
  return suite;
}

#else

bool bell_suite_available() {
  return false;
}

BenchmarkSuite bell_suite(const SuiteRequest&) {
  throw Error(ErrorCategory::kUnsupported,
              "the tabletop bell suite needs vla_audio (configure VLA_MODULES with audio)");
}

#endif

}  // namespace vla::sim::tabletop
