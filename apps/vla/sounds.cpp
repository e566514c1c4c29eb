// `vla sounds`: writes a split of the sound corpus (vla/audio/corpus.h) as WAV files plus a
// clips.jsonl of labels and captions, the data of seed 003's audio-text alignment stage.
//
//   vla sounds --out data/sounds --clips 5000 --split train --speech 200
//   -> data/sounds/train/000000.wav ... + data/sounds/train/clips.jsonl
//      ({"file", "labels", "caption", "seed"} per line), data/sounds/speech_bank/ (espeak-ng)
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "vla/audio/corpus.h"
#include "vla/audio/speech_bank.h"
#include "vla/audio/wav.h"
#include "vla/core/file_io.h"
#include "vla/core/progress.h"

namespace vla::app {
namespace {

namespace fs = std::filesystem;

struct SoundsOptions {
  std::string out;
  int clips = 100;
  std::string split = "train";
  std::uint64_t seed = 0;
  std::string speech_bank;
  int speech = 0;
  int max_sounds = 3;
};

void run_sounds(const SoundsOptions& o) {
  audio::CorpusOptions corpus_options;
  corpus_options.seed = o.seed;
  corpus_options.max_sounds = o.max_sounds;
  const audio::CorpusSplit split = audio::parse_corpus_split(o.split);
  if (o.speech > 0) {
    // A fresh bank beside the clips: the speech class is real espeak-ng speech.
    const fs::path bank_dir = fs::path(o.out) / "speech_bank";
    std::cerr << "rendering " << o.speech << " utterances with espeak-ng into " << bank_dir.string()
              << "\n";
    audio::build_speech_bank(bank_dir.string(), o.speech, o.seed);
    corpus_options.speech_dir = bank_dir.string();
  } else {
    corpus_options.speech_dir = o.speech_bank;
  }
  const audio::SoundCorpus corpus(corpus_options);
  const fs::path dir = fs::path(o.out) / o.split;
  fs::create_directories(dir);
  std::string jsonl;
  std::map<std::string, int> per_class;
  ProgressBar::Options bar_options;
  bar_options.unit = "clips";
  ProgressBar bar("sounds", o.clips, bar_options);
  for (int i = 0; i < o.clips; ++i) {
    const audio::CorpusClip clip = corpus.clip(split, static_cast<std::uint64_t>(i));
    char name[32];
    std::snprintf(name, sizeof name, "%06d.wav", i);
    audio::write_wav((dir / name).string(), clip.clip);
    nlohmann::json row = {{"file", name}, {"caption", clip.caption}, {"seed", clip.seed}};
    row["labels"] = nlohmann::json::array();
    for (audio::SoundKind k : clip.labels) {
      row["labels"].push_back(audio::to_string(k));
      ++per_class[audio::to_string(k)];
    }
    jsonl += row.dump() + "\n";
    bar.advance();
  }
  bar.finish();
  // Written last and atomically: a clips.jsonl always lists WAVs that exist.
  write_file_atomic(dir / "clips.jsonl", jsonl);
  std::cout << "wrote " << o.clips << " clips (" << o.split << ", seed " << o.seed << ") to "
            << dir.string() << "\n";
  std::cout << "classes " << corpus.classes().size()
            << (corpus_options.speech_dir.empty() ? " (no speech bank: no speech class)" : "")
            << "\nheld-out pairs:";
  for (const auto& [a, b] : corpus.held_out_pairs()) {
    std::cout << " " << audio::to_string(a) << "+" << audio::to_string(b);
  }
  std::cout << "\nclips per class:";
  for (const auto& [name, count] : per_class) std::cout << " " << name << "=" << count;
  std::cout << "\n";
}

}  // namespace

void add_sounds_command(CLI::App& app) {
  auto o = std::make_shared<SoundsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sounds", "Write sound-corpus clips (WAV + clips.jsonl captions) for audio-text alignment");
  cmd->add_option("--out", o->out, "output directory (clips go to OUT/<split>/)")->required();
  cmd->add_option("--clips", o->clips, "number of clips")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--split", o->split, "train | held_out_clips | held_out_combinations")
      ->check(CLI::IsMember({"train", "held_out_clips", "held_out_combinations"}))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "corpus seed (held-out pairs and clips derive from it)")
      ->capture_default_str();
  cmd->add_option("--max-sounds", o->max_sounds, "classes mixed in one clip: 1..N")
      ->check(CLI::Range(1, 5))
      ->capture_default_str();
  auto* bank = cmd->add_option("--speech-bank", o->speech_bank,
                               "an existing speech bank directory (vla sounds --speech)");
  cmd->add_option("--speech", o->speech,
                  "render N espeak-ng utterances into OUT/speech_bank and use them")
      ->check(CLI::Range(1, 100000))
      ->excludes(bank);
  cmd->callback([o] { run_sounds(*o); });
}

}  // namespace vla::app
