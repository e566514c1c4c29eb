// Encoder pretraining and stage-1 alignment of seed 003, end to end at toy sizes: the corpus,
// the classifier, the text LM, the projector + LoRA and their figures.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/safetensors_torch.h"
#include "vla/policy/policy.h"
#include "vla/train/audio_alignment.h"
#include "vla/train/audio_pretraining.h"
#include "vla/train/audio_text_model.h"
#include "vla/train/transfer_weights.h"

namespace vla::train {
namespace {

AudioPretrainConfig tiny_pretrain() {
  AudioPretrainConfig c;
  c.encoder.widths = {8, 16};
  c.encoder.blocks_per_stage = 1;
  c.encoder.expansion = 2;
  c.encoder.embed_dim = 32;
  c.train_clips = 192;
  c.eval_clips = 64;
  c.steps = 40;
  c.batch_size = 32;
  c.warmup_steps = 5;
  c.log_every = 10;
  return c;
}

// Pretrains once per process into `name` and returns the directory.
std::filesystem::path pretrained(const std::string& name) {
  const std::filesystem::path dir = testing::fresh_path(name);
  pretrain_audio_encoder(tiny_pretrain(), dir);
  return dir;
}

TEST(AudioPretraining, LearnsAndWritesALoadableEncoder) {
  const std::filesystem::path dir = testing::fresh_path("pretrain_writes");
  const AudioPretrainResult r = pretrain_audio_encoder(tiny_pretrain(), dir);
  // BCE starts at ln 2 = 0.69 per logit; one that learned at least the label prior (about two
  // of 21 classes per clip) ends well below, even smoothed over its 40 steps.
  EXPECT_LT(r.final_loss, 0.6);
  EXPECT_GT(r.parameters, 1000);
  EXPECT_GT(r.held_out_clips.clips, 0);
  EXPECT_GE(r.held_out_clips.mean_average_precision, 0.0);
  EXPECT_LE(r.held_out_clips.mean_average_precision, 1.0);
  for (const char* f : {"classifier.safetensors", "config.json", "metrics.json", "loss.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  const auto metrics = nlohmann::json::parse(read_file(dir / "metrics.json"));
  EXPECT_EQ(metrics["parameters"].get<std::int64_t>(), r.parameters);

  PretrainedAudioEncoder loaded = load_audio_encoder(dir);
  EXPECT_EQ(loaded.config.embed_dim, 32);
  EXPECT_FALSE(loaded.classes.empty());
  for (const auto& p : loaded.encoder->parameters()) EXPECT_FALSE(p.requires_grad());
  torch::NoGradGuard no_grad;
  const torch::Tensor waves = torch::randn({2, 16000}) * 0.1;
  const torch::Tensor a = loaded.encoder->forward(waves).clip;
  const torch::Tensor b = load_audio_encoder(dir).encoder->forward(waves).clip;
  EXPECT_TRUE(torch::allclose(a, b));  // the file, not chance, decides the weights
}

TEST(AudioPretraining, BadConfigsAndDirectoriesAreNamed) {
  AudioPretrainConfig c = tiny_pretrain();
  c.batch_size = 1000;
  EXPECT_THROW(c.validate(), Error);
  const std::filesystem::path empty = testing::fresh_dir("pretrain_empty");
  try {
    load_audio_encoder(empty);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("config.json"), std::string::npos) << e.what();
  }
}

AudioAlignConfig tiny_align(const std::filesystem::path& encoder) {
  AudioAlignConfig c;
  c.encoder = encoder.string();
  c.vocab_size = 320;
  c.lm.hidden_size = 32;
  c.lm.intermediate_size = 64;
  c.lm.num_layers = 1;
  c.lm.num_heads = 2;
  c.lm.num_kv_heads = 1;
  c.text_captions = 400;
  c.lm_steps = 30;
  c.train_clips = 128;
  c.eval_clips = 64;
  c.steps = 30;
  c.batch_size = 32;
  c.warmup_steps = 3;
  c.log_every = 10;
  return c;
}

TEST(AudioAlignment, TrainsOnlyTheAdaptersAndWritesTheFigures) {
  const std::filesystem::path encoder = pretrained("align_encoder");
  const std::filesystem::path out = testing::fresh_path("align_out");
  const AudioAlignResult r = align_audio(tiny_align(encoder), out);
  EXPECT_GT(r.trainable_parameters, 0);
  EXPECT_EQ(r.held_out_clips.queries, 64);
  EXPECT_GE(r.held_out_clips.recall_at_5, r.held_out_clips.recall_at_1);
  EXPECT_LE(r.held_out_clips.recall_at_5, 1.0);
  for (const char* f : {"tokenizer.json", "model.safetensors", "config.json", "metrics.json",
                        "loss.png", "held_out_clips_cosines.png", "held_out_clips_pca.png",
                        "held_out_clips_captions.md", "held_out_combinations_captions.md"}) {
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  }
  const std::string captions = read_file(out / "held_out_clips_captions.md");
  EXPECT_NE(captions.find("The sound of"), std::string::npos);

  // A policy that hears takes the aligned encoder, prefix and LM over by name (stage 2's start).
  const AudioAlignConfig c = tiny_align(encoder);
  policy::PolicyConfig pc;
  pc.cameras = {};
  pc.use_audio = true;
  pc.audio_encoder = load_audio_encoder(encoder).config;
  pc.audio_prefix = c.prefix;
  pc.backbone = c.lm;
  pc.action_dim = 2;
  pc.chunk_size = 4;
  auto policy = policy::Policy::create(pc, read_file(out / "tokenizer.json"));
  TransferConfig transfer{out.string(), {"audio_encoder", "audio_prefix", "backbone"}};
  EXPECT_GT(transfer_weights(*policy, transfer), 20u);
  const auto saved = safetensors::load(out / "model.safetensors");
  for (const auto& [name, tensor] : policy->state_tensors()) {
    if (name.rfind("audio_", 0) == 0 || name.rfind("backbone.", 0) == 0) {
      ASSERT_TRUE(saved.count(name)) << name;
      EXPECT_TRUE(torch::equal(saved.at(name), tensor)) << name;
    }
  }
  // Different sounds give different action chunks: the audio reaches the head.
  Observation quiet, loud;
  quiet.instruction = loud.instruction = "If the bell rings, pick up the tape.";
  loud.audio.samples.assign(16000, 0.0f);
  for (int i = 0; i < 16000; ++i) loud.audio.samples[i] = 0.5f * std::sin(i * 0.3f);
  policy->model()->eval();
  auto e1 = policy->new_episode(1), e2 = policy->new_episode(1);
  const auto a = policy->act(quiet, e1).chunk, b = policy->act(loud, e2).chunk;
  EXPECT_FALSE(torch::allclose(a.actions, b.actions));
}

TEST(AudioAlignment, BadAnchorAndEvalSizeAreRejected) {
  AudioAlignConfig c = tiny_align("runs/x");
  c.anchor = "Hark!";
  EXPECT_THROW(c.validate(), Error);
  c = tiny_align("runs/x");
  c.eval_clips = 10;
  EXPECT_THROW(c.validate(), Error);
}

TEST(AudioTextModel, CaptionLossFallsAndOnlyAdaptersMove) {
  torch::manual_seed(0);
  nn::AudioEncoderConfig ec;
  ec.widths = {8};
  ec.blocks_per_stage = 1;
  ec.embed_dim = 16;
  nn::LlamaConfig lm;
  lm.vocab_size = 40;
  lm.hidden_size = 32;
  lm.intermediate_size = 64;
  lm.num_layers = 1;
  lm.num_heads = 2;
  lm.num_kv_heads = 1;
  AudioTextModel model(nn::AudioEncoder(ec), nn::AudioPrefixConfig{}, lm);
  {
    // A trained LM's embeddings are far from their 0.02 init; with tied logits this small no
    // adapter could make one token likely, so give the frozen LM trained-like magnitudes.
    torch::NoGradGuard no_grad;
    model->lm->model->embed_tokens->weight.normal_(0.0, 0.4);
  }
  nn::LoraConfig lora;
  lora.rank = 4;
  lora.alpha = 8;
  nn::apply_lora(*model->lm, lora);
  const torch::Tensor base_before = model->lm->model->embed_tokens->weight.clone();
  std::vector<torch::Tensor> params;
  for (auto& p : model->parameters()) {
    if (p.requires_grad()) params.push_back(p);
  }
  for (auto& p : model->encoder->parameters()) EXPECT_FALSE(p.requires_grad());
  // Two clips (a tone, noise) with different target captions.
  const torch::Tensor t = torch::arange(16000, torch::kFloat32) / 16000.0;
  const torch::Tensor waves =
      torch::stack({torch::sin(t * 2 * M_PI * 500) * 0.3, torch::randn({16000}) * 0.1});
  const torch::Tensor frames = model->encode_frames(waves);
  const torch::Tensor targets = pad_token_rows({{5, 6, 7, 1}, {8, 9, 1}});
  torch::optim::Adam optimizer(params, torch::optim::AdamOptions(1e-2));
  double first = 0, last = 0;
  for (int step = 0; step < 200; ++step) {
    const torch::Tensor loss = model->caption_loss(frames, {3, 4}, targets);
    if (step == 0) first = loss.item<double>();
    last = loss.item<double>();
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
  }
  EXPECT_LT(last, 0.3 * first) << first << " -> " << last;
  EXPECT_TRUE(torch::equal(base_before, model->lm->model->embed_tokens->weight));
  // After learning, each clip continues with its own caption.
  EXPECT_EQ(model->generate(frames.slice(0, 0, 1), {3, 4}, 1, 8),
            (std::vector<text::TokenId>{5, 6, 7}));
  EXPECT_EQ(model->generate(frames.slice(0, 1, 2), {3, 4}, 1, 8),
            (std::vector<text::TokenId>{8, 9}));
}

}  // namespace
}  // namespace vla::train
