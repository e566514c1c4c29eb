// `vla audio`: the audio pathway of seed 003 before any policy sees it (docs/audio_model.md).
//   vla audio pretrain --config configs/audio/encoder.yaml --out runs/audio_encoder
//   vla audio align    --config configs/audio/align.yaml   --out runs/audio_align
// Each prints its held-out scores and writes them (metrics.json, figures) to --out.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "vla/core/config.h"
#include "vla/train/audio_alignment.h"
#include "vla/train/audio_pretraining.h"

namespace vla::app {
namespace {

struct AudioArgs {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  bool print_config = false;
};

void add_common(CLI::App* cmd, AudioArgs& a, const std::string& example) {
  cmd->add_option("--config", a.config, "recipe, e.g. " + example)
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", a.overrides, "override a key: --set steps=200 (repeatable)");
  cmd->add_option("--out", a.out, "output directory")->required();
  cmd->add_flag("--print-config", a.print_config, "print the effective recipe and exit");
}

void print_percent(const std::string& name, double v) {
  std::cout << "  " << std::left << std::setw(28) << name << std::fixed << std::setprecision(1)
            << 100.0 * v << " %\n";
}

void run_pretrain(const AudioArgs& a) {
  const auto config = config::load<train::AudioPretrainConfig>(a.config, a.overrides);
  if (a.print_config) {
    std::cout << config::dump(config);
    return;
  }
  const train::AudioPretrainResult r = train::pretrain_audio_encoder(config, a.out);
  std::cout << "audio encoder: " << r.parameters << " parameters, " << std::setprecision(3)
            << r.steps_per_s << " steps/s, final BCE " << r.final_loss << "\n";
  for (const auto& [name, s] : {std::pair{"held-out clips", r.held_out_clips},
                                std::pair{"held-out combinations", r.held_out_combinations}}) {
    std::cout << name << " (" << s.clips << " clips):\n";
    print_percent("mAP", s.mean_average_precision);
    print_percent("exact label set", s.exact_match);
    print_percent("top-1 (single-sound clips)", s.single_top1);
  }
  std::cout << "wrote " << a.out << "/{classifier.safetensors,config.json,metrics.json,loss.png}\n";
}

void run_align(const AudioArgs& a) {
  const auto config = config::load<train::AudioAlignConfig>(a.config, a.overrides);
  if (a.print_config) {
    std::cout << config::dump(config);
    return;
  }
  const train::AudioAlignResult r = train::align_audio(config, a.out);
  std::cout << "alignment: " << r.trainable_parameters << " trainable parameters, "
            << std::setprecision(3) << r.steps_per_s << " steps/s, text LM loss " << r.text_lm_loss
            << ", final loss " << r.final_loss << "\n";
  for (const auto& [name, s] : {std::pair{"held-out clips", r.held_out_clips},
                                std::pair{"held-out combinations", r.held_out_combinations}}) {
    std::cout << name << " (" << s.queries << " queries, in-batch 64):\n";
    print_percent("Recall@1", s.recall_at_1);
    print_percent("Recall@5", s.recall_at_5);
    print_percent("caption label recall", s.caption_label_recall);
    print_percent("caption label precision", s.caption_label_precision);
  }
  std::cout << "wrote " << a.out << "/{metrics.json,*_cosines.png,*_pca.png,*_captions.md}\n";
}

}  // namespace

void add_audio_command(CLI::App& app) {
  CLI::App* audio =
      app.add_subcommand("audio", "Audio encoder pretraining and audio-text alignment");
  audio->require_subcommand(1);
  auto p = std::make_shared<AudioArgs>();
  CLI::App* pretrain = audio->add_subcommand(
      "pretrain", "Pretrain the audio encoder as a sound classifier on the corpus");
  add_common(pretrain, *p, "configs/audio/encoder.yaml");
  pretrain->callback([p] { run_pretrain(*p); });
  auto l = std::make_shared<AudioArgs>();
  CLI::App* align = audio->add_subcommand(
      "align", "Stage 1: align the frozen encoder with a language model (InfoNCE + captions)");
  add_common(align, *l, "configs/audio/align.yaml");
  align->callback([l] { run_align(*l); });
}

}  // namespace vla::app
