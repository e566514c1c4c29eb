// Audio encoder: log-mel parity with vla::audio::log_mel, shapes, batch independence, gradient
// flow, size, config errors, and a small task it must learn.
#include "vla/nn/audio_encoder.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <functional>
#include <string>

#include "vla/audio/spectrogram.h"
#include "vla/core/error.h"

namespace vla::nn {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Noise at `noise` amplitude plus a sine of `tone_hz` at `tone` amplitude, [B, N].
torch::Tensor noise_and_tone(std::int64_t b, std::int64_t n, double noise, double tone,
                             double tone_hz, double rate = 16000.0) {
  torch::Tensor t = torch::arange(n, torch::kDouble) / rate;
  torch::Tensor phase = torch::rand({b, 1}, torch::kDouble) * 2.0 * kPi;
  torch::Tensor x = noise * torch::randn({b, n}, torch::kDouble) +
                    tone * torch::sin(2.0 * kPi * tone_hz * t.unsqueeze(0) + phase);
  return x.to(torch::kFloat);
}

AudioEncoderConfig tiny_config() {
  AudioEncoderConfig c;
  c.n_fft = 256;
  c.n_mels = 32;
  c.widths = {8, 16};
  c.blocks_per_stage = 1;
  c.expansion = 2;
  c.embed_dim = 16;
  c.groups = 4;
  return c;
}

// Each stride-2 convolution (the stem and every stage) maps L to ceil(L / 2).
std::int64_t reduced_frames(std::int64_t frames, std::size_t stages) {
  for (std::size_t i = 0; i < 1 + stages; ++i) frames = (frames + 1) / 2;
  return frames;
}

TEST(AudioLogMel, MatchesAudioLogMel) {
  torch::manual_seed(0);
  struct Case {
    std::int64_t n_mels, n_fft, hop, n;
  };
  // 400: a non-power-of-two FFT; 128 mels over 201 bins: low filters narrower than a bin.
  for (const Case& k :
       {Case{64, 512, 160, 16000}, Case{80, 400, 160, 8001}, Case{128, 400, 100, 4099}}) {
    AudioEncoderConfig c;
    c.n_mels = k.n_mels;
    c.n_fft = k.n_fft;
    c.hop = k.hop;
    LogMel log_mel(c);
    torch::Tensor waves = noise_and_tone(2, k.n, 0.05, 0.3, 440.0);
    torch::Tensor got = log_mel->forward(waves);
    ASSERT_EQ(got.sizes(), (torch::IntArrayRef{2, 1, 1 + k.n / k.hop, k.n_mels}));
    for (std::int64_t b = 0; b < 2; ++b) {
      torch::Tensor row = waves[b].contiguous();
      AudioClip clip;
      clip.samples.assign(row.data_ptr<float>(), row.data_ptr<float>() + k.n);
      const auto want = audio::log_mel(clip, static_cast<int>(k.n_mels), static_cast<int>(k.n_fft),
                                       static_cast<int>(k.hop));
      ASSERT_EQ(static_cast<std::int64_t>(want.size()), got.size(2));
      double worst = 0.0;
      auto g = got.accessor<float, 4>();
      for (std::size_t f = 0; f < want.size(); ++f) {
        for (std::int64_t m = 0; m < k.n_mels; ++m) {
          worst = std::max(worst, std::abs(double(g[b][0][f][m]) - want[f][m]));
        }
      }
      EXPECT_LT(worst, 1e-3) << "n_mels " << k.n_mels << " n_fft " << k.n_fft;
    }
  }
  AudioEncoderConfig c;
  LogMel log_mel(c);
  EXPECT_TRUE(log_mel->parameters().empty());  // the filterbank is a buffer, not trained
  EXPECT_NE(log_mel->named_buffers().find("filters"), nullptr);
  EXPECT_THROW(log_mel->forward(torch::zeros({16000})), vla::Error);
}

TEST(AudioEncoder, Shapes) {
  torch::manual_seed(1);
  AudioEncoderConfig c;
  AudioEncoder encoder(c);
  for (std::int64_t n : {16000, 12345, 161}) {
    AudioEmbedding e = encoder->forward(torch::randn({3, n}) * 0.1);
    const std::int64_t t = reduced_frames(1 + n / c.hop, c.widths.size());
    EXPECT_EQ(e.frames.sizes(), (torch::IntArrayRef{3, t, c.embed_dim})) << "N " << n;
    EXPECT_EQ(e.clip.sizes(), (torch::IntArrayRef{3, c.embed_dim}));
    EXPECT_TRUE(torch::allclose(e.clip, e.frames.mean(1), 1e-5, 1e-6));
  }
  EXPECT_EQ(reduced_frames(101, 4), 4);
  AudioClassifier classifier(c, 7);
  EXPECT_EQ(classifier->forward(torch::randn({2, 16000})).sizes(), (torch::IntArrayRef{2, 7}));
}

TEST(AudioEncoder, BatchRowsAreIndependent) {
  torch::manual_seed(2);
  AudioEncoder encoder(AudioEncoderConfig{});
  encoder->eval();
  torch::NoGradGuard no_grad;
  torch::Tensor waves = noise_and_tone(4, 16000, 0.1, 0.2, 500.0);
  waves[3] *= 0.01;  // a quiet row: batch statistics would pull it towards the others
  AudioEmbedding all = encoder->forward(waves);
  for (std::int64_t b : {0, 3}) {
    AudioEmbedding one = encoder->forward(waves.slice(0, b, b + 1));
    EXPECT_LT((one.frames[0] - all.frames[b]).abs().max().item<double>(), 1e-5);
    EXPECT_LT((one.clip[0] - all.clip[b]).abs().max().item<double>(), 1e-5);
  }
}

TEST(AudioEncoder, GradientsReachEveryParameter) {
  torch::manual_seed(3);
  AudioClassifier model(AudioEncoderConfig{}, 5);
  torch::Tensor logits = model->forward(noise_and_tone(2, 16000, 0.1, 0.2, 500.0));
  torch::Tensor targets = torch::randint(0, 2, {2, 5}).to(torch::kFloat);
  torch::binary_cross_entropy_with_logits(logits, targets).backward();
  for (const auto& p : model->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
  }
}

TEST(AudioEncoder, DefaultSize) {
  AudioEncoder encoder(AudioEncoderConfig{});
  std::int64_t count = 0;
  for (const auto& p : encoder->parameters()) count += p.numel();
  EXPECT_GE(count, 1'000'000);
  EXPECT_LE(count, 10'000'000);
}

TEST(AudioEncoderConfig, ValidateNamesTheField) {
  auto expect_bad = [](const std::function<void(AudioEncoderConfig&)>& edit,
                       const std::string& field) {
    AudioEncoderConfig c;
    edit(c);
    try {
      c.validate();
      ADD_FAILURE() << "no error for " << field;
    } catch (const vla::Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::kBadConfig) << field;
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  AudioEncoderConfig{}.validate();
  tiny_config().validate();
  expect_bad([](AudioEncoderConfig& c) { c.widths.clear(); }, "widths");
  expect_bad([](AudioEncoderConfig& c) { c.widths = {32, 0}; }, "widths");
  expect_bad([](AudioEncoderConfig& c) { c.groups = 3; }, "groups");
  expect_bad([](AudioEncoderConfig& c) { c.widths = {32, 36}; }, "groups");  // 8 ∤ 36
  expect_bad([](AudioEncoderConfig& c) { c.groups = 0; }, "groups");
  expect_bad([](AudioEncoderConfig& c) { c.n_mels = 257; }, "n_mels");
  expect_bad([](AudioEncoderConfig& c) { c.n_mels = 0; }, "n_mels");
  expect_bad([](AudioEncoderConfig& c) { c.hop = 0; }, "hop");
  expect_bad([](AudioEncoderConfig& c) { c.n_fft = 8; }, "n_fft");
  expect_bad([](AudioEncoderConfig& c) { c.sample_rate = 0; }, "sample_rate");
  expect_bad([](AudioEncoderConfig& c) { c.expansion = 0; }, "expansion");
  expect_bad([](AudioEncoderConfig& c) { c.blocks_per_stage = 0; }, "blocks_per_stage");
  expect_bad([](AudioEncoderConfig& c) { c.embed_dim = 0; }, "embed_dim");
  AudioEncoderConfig odd;
  odd.groups = 6;
  odd.widths = {24, 48};
  odd.expansion = 1;
  odd.validate();  // 6 divides 24 and 48 and their expansions
  AudioEncoderConfig bad;
  bad.hop = 0;
  EXPECT_THROW(AudioEncoder{bad}, vla::Error);  // constructors validate
}

// A 500 Hz tone against white noise at the same loudness (so level alone cannot tell them
// apart): the classifier must learn it from 16 clips and then label fresh clips.
TEST(AudioClassifier, LearnsToneFromNoise) {
  torch::manual_seed(4);
  auto make = [](std::int64_t per_class) {
    const std::int64_t n = 4000;  // 0.25 s
    torch::Tensor gain = 0.05 + 0.2 * torch::rand({2 * per_class, 1});
    torch::Tensor tones = noise_and_tone(per_class, n, 0.0, std::sqrt(2.0), 500.0);
    torch::Tensor noise = torch::randn({per_class, n});
    torch::Tensor waves = torch::cat({tones, noise}) * gain;  // both RMS = gain
    torch::Tensor labels = torch::zeros({2 * per_class, 2});
    labels.slice(0, 0, per_class).select(1, 0).fill_(1.0);
    labels.slice(0, per_class).select(1, 1).fill_(1.0);
    return std::make_pair(waves, labels);
  };
  const auto [waves, labels] = make(8);
  AudioClassifier model(tiny_config(), 2);
  torch::optim::Adam adam(model->parameters(), torch::optim::AdamOptions(3e-3));
  const double first =
      torch::binary_cross_entropy_with_logits(model->forward(waves), labels).item<double>();
  double loss = first;
  for (int step = 0; step < 40; ++step) {
    adam.zero_grad();
    torch::Tensor l = torch::binary_cross_entropy_with_logits(model->forward(waves), labels);
    l.backward();
    adam.step();
    loss = l.item<double>();
  }
  EXPECT_LT(loss, 0.2 * first);
  const auto [test_waves, test_labels] = make(8);
  torch::NoGradGuard no_grad;
  model->eval();
  torch::Tensor predicted = (model->forward(test_waves) > 0).to(torch::kFloat);
  EXPECT_TRUE(torch::equal(predicted, test_labels)) << predicted;
}

}  // namespace
}  // namespace vla::nn
