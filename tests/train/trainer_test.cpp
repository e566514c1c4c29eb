// End-to-end trainer runs on tiny recorded datasets: the loss falls, a resumed run equals an
// uninterrupted one (step, optimizer moments, RNG, weights), frozen tensors stay bit-identical
// through a head-only stage and a LoRA stage, and bad datasets fail naming the problem.
#include "vla/train/trainer.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "fixtures.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/safetensors_torch.h"
#include "vla/data/frame_dataset.h"
#include "vla/train/checkpoint.h"
#include "vla/train/example_source.h"

namespace vla::train {
namespace {

namespace fs = std::filesystem;
using testing::tiny_config;
using vla::testing::fresh_dir;

TrainOptions quiet() {
  TrainOptions o;
  o.progress = false;
  return o;
}

std::map<std::string, torch::Tensor> tensors_of(const fs::path& checkpoint, const char* file) {
  auto t = safetensors::load(checkpoint / file);
  for (auto& [n, v] : t) v = v.clone();
  return t;
}

void expect_same_tensors(const std::map<std::string, torch::Tensor>& a,
                         const std::map<std::string, torch::Tensor>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, t] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(torch::equal(t, b.at(name))) << name << " differs";
  }
}

using testing::error_of;

TEST(Trainer, FlowLossFallsOnTinyEpisodes) {
  const fs::path dir = fresh_dir("loss_falls");
  testing::record_twist_episodes(dir / "episodes");
  TrainConfig c = tiny_config("tiny_flow.yaml", {"data.path=" + (dir / "episodes").string()});
  Trainer trainer(c, dir / "run", quiet());
  const TrainSummary s = trainer.run();
  EXPECT_EQ(s.steps, 100);
  // Stated factor: the mean loss of steps 91–100 is at most half that of steps 1–10.
  EXPECT_LT(s.last_loss, 0.5 * s.first_loss) << s.first_loss << " -> " << s.last_loss;
  EXPECT_TRUE(std::isfinite(s.last_val_loss));
  // The run directory: metrics, plots, checkpoints with a `latest` pointer, a loadable policy.
  EXPECT_TRUE(fs::exists(dir / "run" / "metrics.jsonl"));
  EXPECT_TRUE(fs::exists(dir / "run" / "loss.png"));
  EXPECT_TRUE(fs::exists(dir / "run" / "lr.png"));
  const fs::path latest = latest_checkpoint(dir / "run");
  EXPECT_EQ(latest.filename(), "step_000100");
  EXPECT_TRUE(fs::exists(latest / "loss.png"));
  EXPECT_TRUE(fs::exists(dir / "run" / "checkpoints" / "step_000050"));
  auto policy = policy::Policy::load(latest);
  EXPECT_EQ(policy->config().head, "flow");
  int train_lines = 0, val_lines = 0;
  std::ifstream in(dir / "run" / "metrics.jsonl");
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("loss")) {
      ++train_lines;
      EXPECT_TRUE(j.contains("lr") && j.contains("grad_norm") && j.contains("examples_per_s"));
    }
    if (j.contains("val_loss")) ++val_lines;
  }
  EXPECT_EQ(train_lines, 10);  // log_every 10
  EXPECT_EQ(val_lines, 4);     // eval_every 25
}

TEST(Trainer, ResumeContinuesExactlyLikeAnUninterruptedRun) {
  const fs::path dir = fresh_dir("resume");
  testing::record_twist_episodes(dir / "episodes", 3);
  const std::vector<std::string> set = {"data.path=" + (dir / "episodes").string(),
                                        "steps=20",
                                        "checkpoint_every=5",
                                        "keep_checkpoints=10",
                                        "eval_every=5",
                                        "log_every=1",
                                        "data.augment.shift_px=1",
                                        "data.augment.brightness=0.1",
                                        "ema.enabled=true",
                                        "ema.decay=0.9"};
  const TrainConfig c = tiny_config("tiny_flow.yaml", set);
  Trainer(c, dir / "straight", quiet()).run();

  TrainOptions first = quiet();
  first.stop_after_step = 8;  // between checkpoints: the stop writes its own
  const TrainSummary part = Trainer(c, dir / "resumed", first).run();
  EXPECT_EQ(part.steps, 8);
  const fs::path at8 = latest_checkpoint(dir / "resumed");
  EXPECT_EQ(at8.filename(), "step_000008");
  EXPECT_EQ(read_trainer_state(at8).state.step, 8);
  EXPECT_EQ(read_trainer_state(at8).state.optimizer_steps, 8);

  // A fresh (non-resume) run into a directory with a checkpoint is refused.
  EXPECT_NE(error_of([&] { Trainer(c, dir / "resumed", quiet()).run(); }).find("--resume"),
            std::string::npos);

  TrainOptions again = quiet();
  again.resume = true;
  const TrainSummary rest = Trainer(c, dir / "resumed", again).run();
  EXPECT_EQ(rest.steps, 20);
  // Same step counter, optimizer moments, RNG state, EMA and live weights as the straight run,
  // at a checkpoint after the resume and at the end.
  for (const char* step : {"step_000010", "step_000020"}) {
    const fs::path a = dir / "straight" / "checkpoints" / step;
    const fs::path b = dir / "resumed" / "checkpoints" / step;
    SCOPED_TRACE(step);
    expect_same_tensors(tensors_of(a, "trainer_state.safetensors"),
                        tensors_of(b, "trainer_state.safetensors"));
    expect_same_tensors(tensors_of(a, "model.safetensors"), tensors_of(b, "model.safetensors"));
    EXPECT_EQ(read_trainer_state(a).state.cursor, read_trainer_state(b).state.cursor);
  }
  // metrics.jsonl describes one run: the same losses step by step.
  auto losses = [](const fs::path& run) {
    std::vector<std::pair<std::int64_t, double>> out;
    std::ifstream in(run / "metrics.jsonl");
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line);
      out.emplace_back(j.at("step").get<std::int64_t>(),
                       j.contains("loss") ? j["loss"].get<double>() : j["val_loss"].get<double>());
    }
    return out;
  };
  EXPECT_EQ(losses(dir / "straight"), losses(dir / "resumed"));
}

TEST(Trainer, StageFreezingLeavesFrozenTensorsBitIdentical) {
  const fs::path dir = fresh_dir("freeze");
  testing::record_frames(dir / "frames");
  const TrainConfig c = tiny_config(
      "tiny_json.yaml",
      {"data.path=" + (dir / "frames").string(), "checkpoint_every=1", "keep_checkpoints=20"});
  const TrainSummary s = Trainer(c, dir / "run", quiet()).run();
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_LT(s.stages[0].parameters.trainable, s.stages[0].parameters.total);
  EXPECT_GT(s.stages[1].parameters.adapter, 0);
  EXPECT_EQ(s.stages[1].parameters.trainable, s.stages[1].parameters.adapter);  // bias: none
  EXPECT_FALSE(s.stages[1].lora_layers.empty());
  const fs::path ck = dir / "run" / "checkpoints";
  const auto at1 = tensors_of(ck / "step_000001", "model.safetensors");
  const auto at4 = tensors_of(ck / "step_000004", "model.safetensors");  // end of stage 1
  const auto at8 = tensors_of(ck / "step_000008", "model.safetensors");  // end of stage 2
  int trained = 0;
  for (const auto& [name, t] : at1) {
    const bool stage1 = name.rfind("projector.", 0) == 0 || name.rfind("head.", 0) == 0;
    if (stage1) {
      trained += torch::equal(t, at4.at(name)) ? 0 : 1;
    } else {
      EXPECT_TRUE(torch::equal(t, at4.at(name))) << name << " changed while frozen in stage 1";
    }
  }
  EXPECT_GT(trained, 0);
  int adapters = 0;
  for (const auto& [name, t] : at8) {
    if (name.find("lora_") != std::string::npos) {
      ++adapters;
      continue;
    }
    ASSERT_TRUE(at4.count(name)) << name;
    EXPECT_TRUE(torch::equal(t, at4.at(name))) << name << " changed while frozen in stage 2";
  }
  EXPECT_GT(adapters, 0);
  // The LoRA checkpoint loads as a policy with its adapters.
  EXPECT_GT(policy::Policy::load(ck / "step_000008")->parameters().adapter, 0);
}

TEST(ExampleSource, FrameMirrorSwapsOnlyTheTurnsTowardAVisibleTarget) {
  const fs::path dir = fresh_dir("mirror");
  testing::record_frames(dir / "frames");
  testing::record_qa(dir / "qa");
  DataConfig data;
  SampleSpec spec;
  spec.continuous = false;
  const SplitSources f = open_source({"frames", (dir / "frames").string(), 1.0}, data, spec);
  const std::string left =
      R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": false}})";
  const std::string right =
      R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": true}})";
  std::map<std::string, int> swapped;
  for (const auto& half : {f.train, f.test}) {
    for (std::size_t i = 0; i < half->size(); ++i) {
      Example e = half->get(i);
      const std::string before = e.text;
      ASSERT_TRUE(half->mirror(e)) << before;
      if (before == left) {
        EXPECT_EQ(e.text, right);
      } else if (before == right) {
        EXPECT_EQ(e.text, left);
      } else {
        EXPECT_EQ(e.text, before);  // the 30° search turn, moves and stops keep their label
      }
      if (e.text != before) ++swapped[before];
      Example twice = e;
      ASSERT_TRUE(half->mirror(twice));
      EXPECT_EQ(twice.text, before);  // mirroring twice is the identity
    }
  }
  EXPECT_GT(swapped[left], 0);
  EXPECT_GT(swapped[right], 0);
  // QA answers speak of left and right in words: a QA source never mirrors.
  const SplitSources q = open_source({"qa", (dir / "qa").string(), 1.0}, data, spec);
  Example e = q.train->get(0);
  const std::string answer = e.text;
  EXPECT_FALSE(q.train->mirror(e));
  EXPECT_EQ(e.text, answer);
}

TEST(Trainer, QaStageTrainsTheTextLossAndSplitsByImage) {
  const fs::path dir = fresh_dir("qa");
  testing::record_qa(dir / "qa");
  testing::record_frames(dir / "frames");
  // Stage 1 on QA only (text loss), stage 2 a frames + QA co-training mix.
  const TrainConfig c = tiny_config(
      "tiny_json.yaml",
      {"data.path=" + (dir / "frames").string(), "stages[0].trainable=[]",
       "stages[0].data=[{kind: qa, path: " + (dir / "qa").string() + "}]",
       "stages[1].data=[{kind: frames, path: " + (dir / "frames").string() +
           ", weight: 1}, {kind: qa, path: " + (dir / "qa").string() + ", weight: 1}]"});
  const TrainSummary s = Trainer(c, dir / "run", quiet()).run();
  EXPECT_EQ(s.steps, 8);
  EXPECT_TRUE(std::isfinite(s.last_loss));
  EXPECT_TRUE(std::isfinite(s.last_val_loss));
  EXPECT_EQ(s.stages[0].parameters.trainable, s.stages[0].parameters.total);  // [] = everything
  // Every question about one scene falls on the same side of the split.
  DataConfig data;
  SampleSpec spec;
  spec.continuous = false;
  const SplitSources q = open_source({"qa", (dir / "qa").string(), 1.0}, data, spec);
  EXPECT_EQ(q.units, 6u);
  std::set<std::string> train_questions_images, test_images;
  auto image_key = [](const Example& e) {
    const Image& img = e.observation.images.at("front");
    return std::string(img.pixels.begin(), img.pixels.end());
  };
  for (std::size_t i = 0; i < q.train->size(); ++i) {
    train_questions_images.insert(image_key(q.train->get(i)));
  }
  for (std::size_t i = 0; i < q.test->size(); ++i) test_images.insert(image_key(q.test->get(i)));
  EXPECT_EQ(test_images.size(), 1u);  // round(6 · 0.2) scenes
  EXPECT_EQ(q.test->size(), 3u);      // with all three of their questions
  for (const auto& img : test_images) EXPECT_EQ(train_questions_images.count(img), 0u);
}

TEST(Trainer, BadDatasetsAndPatternsFailNamingTheProblem) {
  const fs::path dir = fresh_dir("bad_data");
  const std::string missing = (dir / "nowhere").string();
  EXPECT_NE(error_of([&] {
              Trainer(tiny_config("tiny_flow.yaml", {"data.path=" + missing}), dir / "r1", quiet());
            }).find(missing),
            std::string::npos);
  // A frame set whose CSV has the wrong header.
  fs::create_directories(dir / "frames" / "images");
  write_file_atomic(dir / "frames" / "labels.csv", "image,text\na.png,go\n");
  const std::string header = error_of([&] {
    Trainer(tiny_config("tiny_json.yaml", {"data.path=" + (dir / "frames").string()}), dir / "r2",
            quiet());
  });
  EXPECT_NE(header.find("labels.csv"), std::string::npos) << header;
  // A row naming an image that is not there.
  data::write_frame_csv(dir / "frames" / "labels.csv", {{"gone.png", "go", "{}"}});
  const std::string image = error_of([&] {
    Trainer(tiny_config("tiny_json.yaml", {"data.path=" + (dir / "frames").string()}), dir / "r3",
            quiet());
  });
  EXPECT_NE(image.find("gone.png"), std::string::npos) << image;
  // Frame labels are JSON commands: a continuous head cannot use them.
  const std::string head = error_of([&] {
    Trainer(tiny_config("tiny_flow.yaml",
                        {"data.path=" + (dir / "frames").string(), "data.kind=frames"}),
            dir / "r4", quiet());
  });
  EXPECT_NE(head.find("policy.head: json"), std::string::npos) << head;
  // Episodes whose actions do not have policy.action_dim values.
  testing::record_twist_episodes(dir / "episodes", 2);
  const std::string dim = error_of([&] {
    Trainer(tiny_config("tiny_flow.yaml",
                        {"data.path=" + (dir / "episodes").string(), "policy.action_dim=3"}),
            dir / "r5", quiet());
  });
  EXPECT_NE(dim.find("action_dim"), std::string::npos) << dim;
  // A trainable pattern that selects nothing.
  const std::string pattern = error_of([&] {
    Trainer(tiny_config("tiny_flow.yaml", {"data.path=" + (dir / "episodes").string(),
                                           "stages=[{name: a, steps: 1, trainable: [decoder]}]"}),
            dir / "r6", quiet())
        .run();
  });
  EXPECT_NE(pattern.find("stages[0].trainable[0]"), std::string::npos) << pattern;
}

// Episodes feed every camera the policy lists ("front" from obs/front, the others from
// obs/<name>), each augmented, and a camera the dataset lacks fails before training starts.
TEST(Trainer, TwoCameraTabletopRecipeTrainsAndAMissingCameraIsNamed) {
  const fs::path dir = fresh_dir("two_cameras");
  const std::string episodes = testing::record_tabletop_episodes(dir / "episodes").string();
  const std::vector<std::string> tabletop = {"data.path=" + episodes,
                                             "policy.state_dim=7",
                                             "policy.action_dim=7",
                                             "policy.cameras=[front, overhead]",
                                             "data.augment={shift_px: 2, brightness: 0.1}",
                                             "steps=3",
                                             "eval_every=3",
                                             "checkpoint_every=3"};
  DataConfig data;
  SampleSpec spec;
  spec.cameras = {"front", "overhead"};
  spec.chunk_size = 4;
  spec.action_dim = 7;
  const SplitSources s = open_source({"episodes", episodes, 1.0}, data, spec);
  const Example e = s.train->get(0);
  ASSERT_EQ(e.observation.images.size(), 2u);
  EXPECT_NE(e.observation.images.at("front"), e.observation.images.at("overhead"));

  Trainer trainer(tiny_config("tiny_flow.yaml", tabletop), dir / "run", quiet());
  const TrainSummary summary = trainer.run();
  EXPECT_EQ(summary.steps, 3);
  EXPECT_TRUE(std::isfinite(summary.last_loss));
  auto policy = policy::Policy::load(latest_checkpoint(dir / "run"));
  EXPECT_EQ(policy->config().cameras, (std::vector<std::string>{"front", "overhead"}));

  std::vector<std::string> wrist = tabletop;
  wrist[3] = "policy.cameras=[front, wrist]";
  const std::string missing =
      error_of([&] { Trainer(tiny_config("tiny_flow.yaml", wrist), dir / "r2", quiet()); });
  EXPECT_NE(missing.find("'wrist'"), std::string::npos) << missing;
  EXPECT_NE(missing.find(episodes), std::string::npos) << missing;
  EXPECT_NE(missing.find("front, overhead"), std::string::npos) << missing;  // what it has
  EXPECT_FALSE(fs::exists(dir / "r2" / "metrics.jsonl"));  // refused before any step

  // A frame set holds one image per row: a two-camera policy is refused naming the kind.
  testing::record_frames(dir / "frames");
  const std::string frames = error_of([&] {
    Trainer(tiny_config("tiny_json.yaml", {"data.path=" + (dir / "frames").string(),
                                           "policy.cameras=[front, overhead]"}),
            dir / "r3", quiet());
  });
  EXPECT_NE(frames.find("frames set"), std::string::npos) << frames;
  EXPECT_NE(frames.find("front, overhead"), std::string::npos) << frames;
}

TEST(Trainer, InitStartsFromACheckpointsWeightsAndChecksItsArchitecture) {
  const fs::path dir = fresh_dir("init");
  testing::record_twist_episodes(dir / "episodes");
  const std::string data = "data.path=" + (dir / "episodes").string();
  Trainer(tiny_config("tiny_flow.yaml", {data, "steps=3"}), dir / "a", quiet()).run();
  const fs::path a = latest_checkpoint(dir / "a");
  // B trains only the head for one step from A: everything else must be A's, bit for bit
  // (a fresh start from seed 8 would differ everywhere), the head must move.
  const TrainConfig b = tiny_config("tiny_flow.yaml", {data, "seed=8", "init=" + a.string(),
                                                       "stages=[{name: head, steps: 1, "
                                                       "trainable: [head]}]"});
  Trainer(b, dir / "b", quiet()).run();
  const auto wa = tensors_of(a, "model.safetensors");
  const auto wb = tensors_of(latest_checkpoint(dir / "b"), "model.safetensors");
  ASSERT_EQ(wa.size(), wb.size());
  int head_changed = 0;
  for (const auto& [name, t] : wa) {
    ASSERT_TRUE(wb.count(name)) << name;
    if (name.rfind("head.", 0) == 0) {
      head_changed += torch::equal(t, wb.at(name)) ? 0 : 1;
    } else {
      EXPECT_TRUE(torch::equal(t, wb.at(name))) << name << " is not the init checkpoint's";
    }
  }
  EXPECT_GT(head_changed, 0);
  // Another architecture than the checkpoint's is refused, naming the key.
  const std::string msg = error_of([&] {
    Trainer(tiny_config("tiny_flow.yaml", {data, "init=" + a.string(), "policy.chunk_size=6"}),
            dir / "c", quiet())
        .run();
  });
  EXPECT_NE(msg.find("policy.chunk_size"), std::string::npos) << msg;
  EXPECT_NE(error_of([&] {
              Trainer(tiny_config("tiny_flow.yaml", {data, "init=" + (dir / "nope").string()}),
                      dir / "d", quiet())
                  .run();
            }).find("not a checkpoint directory"),
            std::string::npos);
}

// How the JSON head decodes is the recipe's, not the checkpoint's: a fine-tuning round may change
// the vote and k, and the weights it starts from (LoRA adapters included) are still the
// checkpoint's.
TEST(Trainer, InitTakesTheRecipesJsonDecodingSettings) {
  const fs::path dir = fresh_dir("init_decoding");
  testing::record_frames(dir / "frames");
  const std::string data = "data.path=" + (dir / "frames").string();
  Trainer(tiny_config("tiny_json.yaml", {data}), dir / "a", quiet()).run();
  const fs::path a = latest_checkpoint(dir / "a");
  Trainer(tiny_config("tiny_json.yaml",
                      {data, "init=" + a.string(), "policy.json.vote=median_distance",
                       "policy.json.samples=3", "stages=[{name: h, steps: 1, trainable: [head]}]"}),
          dir / "b", quiet())
      .run();
  const fs::path b = latest_checkpoint(dir / "b");
  const auto cb = nlohmann::json::parse(read_file(b / "config.json"));
  const auto& json = cb.contains("policy") ? cb["policy"]["json"] : cb["json"];
  EXPECT_EQ(json["vote"], "median_distance");
  EXPECT_EQ(json["samples"], 3);
  const auto wa = tensors_of(a, "model.safetensors");
  const auto wb = tensors_of(b, "model.safetensors");
  ASSERT_EQ(wa.size(), wb.size());
  int adapters = 0;
  for (const auto& [name, t] : wa) {
    ASSERT_TRUE(wb.count(name)) << name;
    adapters += name.find("lora_") != std::string::npos ? 1 : 0;
    if (name.rfind("head.", 0) != 0) {
      EXPECT_TRUE(torch::equal(t, wb.at(name))) << name << " is not the init checkpoint's";
    }
  }
  EXPECT_GT(adapters, 0);
}

TEST(Trainer, TransferCopiesTheNamedModulesOfAnotherHeadsCheckpoint) {
  const fs::path dir = fresh_dir("transfer");
  testing::record_twist_episodes(dir / "episodes");
  testing::record_frames(dir / "frames");
  Trainer(tiny_config("tiny_flow.yaml", {"data.path=" + (dir / "episodes").string(), "steps=3"}),
          dir / "flow", quiet())
      .run();
  const fs::path flow = latest_checkpoint(dir / "flow");
  const auto wf = tensors_of(flow, "model.safetensors");
  // A JSON policy (another head, tokenizer and vocabulary) takes the flow run's vision encoder
  // and trains only its head: its vision tensors must be the flow run's, bit for bit.
  const std::string frames = "data.path=" + (dir / "frames").string();
  auto json = [&](std::vector<std::string> extra) {
    std::vector<std::string> o = {frames, "transfer.from=" + flow.string(),
                                  "stages=[{name: head, steps: 1, trainable: [head]}]"};
    o.insert(o.end(), extra.begin(), extra.end());
    return tiny_config("tiny_json.yaml", o);
  };
  Trainer(json({"transfer.modules=[vision]"}), dir / "json", quiet()).run();
  const auto wj = tensors_of(latest_checkpoint(dir / "json"), "model.safetensors");
  int vision = 0;
  for (const auto& [name, t] : wj) {
    if (name.rfind("vision.", 0) != 0) continue;
    ASSERT_TRUE(wf.count(name)) << name;
    EXPECT_TRUE(torch::equal(t, wf.at(name))) << name << " is not the flow run's";
    ++vision;
  }
  EXPECT_GT(vision, 4);
  // Without the transfer the same run starts from its own random vision weights.
  Trainer(
      tiny_config("tiny_json.yaml", {frames, "stages=[{name: head, steps: 1, trainable: [head]}]"}),
      dir / "fresh", quiet())
      .run();
  const auto wr = tensors_of(latest_checkpoint(dir / "fresh"), "model.safetensors");
  const std::string patch = "vision.embeddings.patch_embedding.weight";
  ASSERT_TRUE(wr.count(patch) && wf.count(patch));
  EXPECT_FALSE(torch::equal(wr.at(patch), wf.at(patch)));
  // Errors name the problem: a pattern that selects nothing, a tensor of another shape, no
  // checkpoint, transfer together with init.
  std::string msg =
      error_of([&] { Trainer(json({"transfer.modules=[visoin]"}), dir / "e1", quiet()).run(); });
  EXPECT_NE(msg.find("transfer.modules[0]"), std::string::npos) << msg;
  msg = error_of([&] {
    Trainer(json({"transfer.modules=[vision]", "policy.vit.hidden_size=16"}), dir / "e2", quiet())
        .run();
  });
  EXPECT_NE(msg.find("transfer: vision."), std::string::npos) << msg;
  msg = error_of([&] {
    Trainer(tiny_config("tiny_json.yaml", {frames, "transfer.from=" + (dir / "nope").string(),
                                           "transfer.modules=[vision]"}),
            dir / "e3", quiet())
        .run();
  });
  EXPECT_NE(msg.find("not a checkpoint directory"), std::string::npos) << msg;
  msg = error_of([&] {
    tiny_config("tiny_json.yaml", {frames, "init=" + flow.string(),
                                   "transfer.from=" + flow.string(), "transfer.modules=[vision]"});
  });
  EXPECT_NE(msg.find("exclude each other"), std::string::npos) << msg;
}

TEST(Trainer, TransferRefusesNonFiniteSourceWeightsNamingTheTensor) {
  const fs::path dir = fresh_dir("transfer_nan");
  testing::record_twist_episodes(dir / "episodes");
  const std::string data = "data.path=" + (dir / "episodes").string();
  Trainer(tiny_config("tiny_flow.yaml", {data, "steps=1"}), dir / "flow", quiet()).run();
  const fs::path flow = latest_checkpoint(dir / "flow");
  // One NaN in one vision tensor of the source checkpoint.
  auto tensors = tensors_of(flow, "model.safetensors");
  const std::string patch = "vision.embeddings.patch_embedding.weight";
  ASSERT_TRUE(tensors.count(patch));
  tensors.at(patch).view(-1)[3] = std::nan("");
  safetensors::save(flow / "model.safetensors",
                    safetensors::NamedTensors(tensors.begin(), tensors.end()));
  const std::string msg = error_of([&] {
    Trainer(tiny_config("tiny_flow.yaml", {data, "steps=1", "transfer.from=" + flow.string(),
                                           "transfer.modules=[vision]"}),
            dir / "copy", quiet())
        .run();
  });
  EXPECT_NE(msg.find("tensor '" + patch + "' holds NaN or Inf"), std::string::npos) << msg;
}

TEST(Trainer, TransferOfTokenEmbeddingsNeedsTheSameVocabulary) {
  const fs::path dir = fresh_dir("transfer_vocab");
  testing::record_twist_episodes(dir / "episodes");
  const std::string data = "data.path=" + (dir / "episodes").string();
  Trainer(tiny_config("tiny_flow.yaml", {data, "steps=2"}), dir / "a", quiet()).run();
  const fs::path a = latest_checkpoint(dir / "a");
  // The same tokens under other ids (two vocabulary entries swapped): same size, same shapes,
  // but every embedding row copied for those ids would belong to the other token.
  nlohmann::json tok = nlohmann::json::parse(read_file(a / "tokenizer.json"));
  auto& vocab = tok["model"]["vocab"];
  std::swap(*vocab.begin(), *std::next(vocab.begin()));
  write_file_atomic(dir / "swapped.json", tok.dump());
  auto run = [&](const fs::path& tokenizer, const fs::path& out) {
    Trainer(tiny_config("tiny_flow.yaml",
                        {data, "transfer.from=" + a.string(), "transfer.modules=[backbone]",
                         "tokenizer.path=" + tokenizer.string(),
                         "stages=[{name: head, steps: 1, trainable: [head]}]"}),
            out, quiet())
        .run();
  };
  const std::string msg = error_of([&] { run(dir / "swapped.json", dir / "b"); });
  EXPECT_NE(msg.find("embed_tokens"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tokenizer.path"), std::string::npos) << msg;
  // The checkpoint's own tokenizer: the embeddings come across bit for bit.
  run(a / "tokenizer.json", dir / "c");
  const auto wa = tensors_of(a, "model.safetensors");
  const auto wc = tensors_of(latest_checkpoint(dir / "c"), "model.safetensors");
  const std::string embed = "backbone.model.embed_tokens.weight";
  ASSERT_TRUE(wa.count(embed) && wc.count(embed));
  EXPECT_TRUE(torch::equal(wa.at(embed), wc.at(embed)));
}

TEST(Trainer, EpisodeSplitIsByEpisodeAndChunksPadWithZeros) {
  const fs::path dir = fresh_dir("episode_split");
  testing::record_twist_episodes(dir / "episodes", 5);
  DataConfig data;
  SampleSpec spec;
  spec.chunk_size = 200;  // longer than any episode: the tail must be padding
  spec.action_dim = 2;
  const SplitSources s = open_source({"episodes", (dir / "episodes").string(), 1.0}, data, spec);
  EXPECT_EQ(s.units, 5u);
  // One of five episodes is held out whole: the halves share no instruction+state start.
  std::vector<float> chunk;
  std::vector<double> state;
  ASSERT_TRUE(s.train->action_sample(0, chunk, state));
  EXPECT_EQ(chunk.size(), 400u);
  EXPECT_EQ(chunk[398], 0.0F);
  EXPECT_EQ(chunk[399], 0.0F);
  std::set<std::vector<double>> train_starts, test_starts;
  for (std::size_t i = 0; i < s.train->size(); ++i) {
    s.train->action_sample(i, chunk, state);
    train_starts.insert(state);
  }
  for (std::size_t i = 0; i < s.test->size(); ++i) {
    s.test->action_sample(i, chunk, state);
    EXPECT_EQ(train_starts.count(state), 0u) << "a test step also appears in training";
  }
  EXPECT_GT(s.test->size(), 0u);
  // Split twice: the same halves.
  const SplitSources again =
      open_source({"episodes", (dir / "episodes").string(), 1.0}, data, spec);
  EXPECT_EQ(again.train->size(), s.train->size());
  EXPECT_EQ(again.test->size(), s.test->size());
}

}  // namespace
}  // namespace vla::train
