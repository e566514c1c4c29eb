#include "harness/fixtures.h"

#include <cmath>
#include <vector>

#include "vla/core/json_command.h"
#include "vla/text/bpe_trainer.h"

namespace vla::bench {

std::string source_dir() {
  return VLA_BENCH_SOURCE_DIR;
}

const std::string& bench_tokenizer_json() {
  static const std::string json = [] {
    std::vector<std::string> corpus;
    for (int i = 0; i < 50; ++i) {
      corpus.push_back(JsonCommand{JsonCommand::Kind::kMove, 0.1 * i, 0, false}.to_json_text());
      corpus.push_back(JsonCommand{JsonCommand::Kind::kRotate, 0, 10.0 * (i % 3 + 1), i % 2 == 0}
                           .to_json_text());
      corpus.push_back("go to the medical kit and stop next to it");
      corpus.push_back("drive to the red ball");
    }
    text::BpeTrainerConfig cfg;
    cfg.vocab_size = 512;
    cfg.special_tokens = {"<|endoftext|>"};
    return text::train_bpe_tokenizer_json(corpus, cfg);
  }();
  return json;
}

Observation bench_observation(const policy::PolicyConfig& c) {
  Observation obs;
  Image img(static_cast<int>(c.image_size), static_cast<int>(c.image_size), 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = static_cast<std::uint8_t>((i * 31 + i / 7) & 0xff);
  for (const auto& cam : c.cameras) obs.images[cam] = img;
  for (std::int64_t i = 0; i < c.state_dim; ++i)
    obs.state.push_back(0.1 * static_cast<double>(i + 1));
  obs.instruction = "go to the medical kit";
  if (c.use_audio) {  // a second of a 900 Hz ring over faint hash noise, at the encoder's rate
    obs.audio.sample_rate_hz = static_cast<int>(c.audio_encoder.sample_rate);
    obs.audio.samples.resize(static_cast<std::size_t>(c.audio_window_s * obs.audio.sample_rate_hz));
    for (std::size_t i = 0; i < obs.audio.samples.size(); ++i) {
      const double t = static_cast<double>(i) / obs.audio.sample_rate_hz;
      obs.audio.samples[i] =
          static_cast<float>(0.3 * std::sin(2 * M_PI * 900 * t) * std::exp(-t) +
                             0.01 * (((i * 2654435761u) >> 16 & 0xff) / 128.0 - 1));
    }
  }
  return obs;
}

std::shared_ptr<policy::Policy> make_bench_policy(const policy::PolicyConfig& config,
                                                  std::uint64_t seed) {
  auto p = policy::Policy::create(config, bench_tokenizer_json(), seed);
  torch::manual_seed(static_cast<std::int64_t>(seed) + 7);
  torch::Tensor actions = torch::randn({64, config.chunk_size, config.action_dim}) * 0.5 + 0.2;
  torch::Tensor states =
      config.state_dim > 0 ? torch::randn({64, config.state_dim}) * 2.0 + 1.0 : torch::Tensor();
  p->fit_normalizers(actions, states);
  p->model()->eval();
  return p;
}

}  // namespace vla::bench
