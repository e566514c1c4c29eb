#include "vla/core/config.h"

#include <gtest/gtest.h>

#include "vla/core/file_io.h"

namespace {

struct OptimConfig {
  double lr = 2e-4;
  int warmup_steps = 10;
  template <class V>
  void visit(V& v) {
    v("lr", lr);
    v("warmup_steps", warmup_steps);
  }
  void validate() const {
    if (lr <= 0) vla::throw_bad_config("optim.lr must be > 0");
  }
};

struct TrainConfig {
  std::string name = "default";
  bool ema = false;
  std::int64_t steps = 100;
  std::vector<int> lora_ranks = {16, 32, 64};
  OptimConfig optim;
  template <class V>
  void visit(V& v) {
    v("name", name);
    v("ema", ema);
    v("steps", steps);
    v("lora_ranks", lora_ranks);
    v("optim", optim);
  }
};

TrainConfig from_text(const std::string& text, const std::vector<std::string>& overrides = {}) {
  YAML::Node root = vla::config::parse_yaml(text, "test.yaml");
  for (const auto& o : overrides) vla::config::apply_override(root, o);
  return vla::config::from_yaml<TrainConfig>(root, "test.yaml");
}

// The message of the kBadConfig error `load` throws ("" and a test failure if it throws none).
template <class Load>
std::string bad_config_error(Load&& load, const std::string& what) {
  try {
    load();
  } catch (const vla::Error& e) {
    EXPECT_EQ(e.category(), vla::ErrorCategory::kBadConfig);
    return e.what();
  }
  ADD_FAILURE() << "no error for: " << what;
  return "";
}

std::string bad_config_message(const std::string& text,
                               const std::vector<std::string>& overrides = {}) {
  return bad_config_error([&] { from_text(text, overrides); }, text);
}

TEST(Config, DefaultsWhenEmpty) {
  const auto cfg = from_text("");
  EXPECT_EQ(cfg.name, "default");
  EXPECT_EQ(cfg.steps, 100);
  EXPECT_DOUBLE_EQ(cfg.optim.lr, 2e-4);
}

TEST(Config, ReadsNestedValues) {
  const auto cfg = from_text(
      "name: nav\nema: true\nsteps: 5000\nlora_ranks: [8]\n"
      "optim: {lr: 1.0e-3, warmup_steps: 3}\n");
  EXPECT_EQ(cfg.name, "nav");
  EXPECT_TRUE(cfg.ema);
  EXPECT_EQ(cfg.steps, 5000);
  EXPECT_EQ(cfg.lora_ranks, std::vector<int>({8}));
  EXPECT_DOUBLE_EQ(cfg.optim.lr, 1e-3);
  EXPECT_EQ(cfg.optim.warmup_steps, 3);
}

TEST(Config, OverridesWinOverFileAndCreateMissingMaps) {
  const auto cfg = from_text("optim: {lr: 1.0e-3}\n",
                             {"optim.lr=5e-5", "steps=7", "lora_ranks=[1, 2]", "name=with=eq"});
  EXPECT_DOUBLE_EQ(cfg.optim.lr, 5e-5);
  EXPECT_EQ(cfg.steps, 7);
  EXPECT_EQ(cfg.lora_ranks, std::vector<int>({1, 2}));
  EXPECT_EQ(cfg.name, "with=eq");
  const auto created = from_text("", {"optim.warmup_steps=4"});
  EXPECT_EQ(created.optim.warmup_steps, 4);
}

TEST(Config, UnknownKeyIsNamedWithItsPath) {
  const auto message = bad_config_message("optim: {lrr: 1}\n");
  EXPECT_NE(message.find("unknown key 'optim.lrr'"), std::string::npos) << message;
  EXPECT_NE(message.find("lr, warmup_steps"), std::string::npos) << message;
  EXPECT_NE(bad_config_message("", {"optim.nope=1"}).find("optim.nope"), std::string::npos);
}

TEST(Config, WrongTypesAreNamed) {
  EXPECT_NE(bad_config_message("steps: 1.5\n").find("key 'steps': expected an integer"),
            std::string::npos);
  EXPECT_NE(bad_config_message("ema: maybe\n").find("key 'ema': expected true or false"),
            std::string::npos);
  EXPECT_NE(bad_config_message("optim: {lr: fast}\n").find("key 'optim.lr': expected a number"),
            std::string::npos);
  EXPECT_NE(bad_config_message("lora_ranks: [1, x]\n").find("lora_ranks[1]"), std::string::npos);
  EXPECT_NE(bad_config_message("optim: 3\n").find("expected a mapping"), std::string::npos);
  EXPECT_NE(bad_config_message("", {"optim.warmup_steps=99999999999"}).find("in range"),
            std::string::npos);
}

TEST(Config, ValidateRuns) {
  EXPECT_NE(bad_config_message("optim: {lr: -1}\n").find("must be > 0"), std::string::npos);
}

TEST(Config, MalformedYamlAndOverrides) {
  EXPECT_NE(bad_config_message("steps: [1,\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(bad_config_message("", {"noequals"}).find("key=value"), std::string::npos);
  EXPECT_NE(bad_config_message("", {"a..b=1"}).find("empty key"), std::string::npos);
  EXPECT_NE(bad_config_message("steps: 3\n", {"steps.x=1"}).find("not a mapping"),
            std::string::npos);
}

TEST(Config, DumpRoundTripsTheEffectiveConfig) {
  const auto cfg = from_text("name: nav\n", {"optim.lr=0.5", "lora_ranks=[4, 5]"});
  const std::string text = vla::config::dump(cfg);
  EXPECT_NE(text.find("warmup_steps: 10"), std::string::npos) << text;
  const auto again = from_text(text);
  EXPECT_EQ(again.name, "nav");
  EXPECT_DOUBLE_EQ(again.optim.lr, 0.5);
  EXPECT_EQ(again.lora_ranks, std::vector<int>({4, 5}));
  EXPECT_EQ(vla::config::dump(again), text);
}

TEST(Config, LoadsFileWithOverrides) {
  const std::filesystem::path path = std::filesystem::path(VLA_TEST_TMP_DIR) / "train.yaml";
  vla::write_file_atomic(path, "steps: 12\n");
  const auto cfg = vla::config::load<TrainConfig>(path, {"ema=true"});
  EXPECT_EQ(cfg.steps, 12);
  EXPECT_TRUE(cfg.ema);
  EXPECT_THROW(vla::config::load<TrainConfig>("/nonexistent/x.yaml"), vla::Error);
}

// Writes `text` to VLA_TEST_TMP_DIR/base_test/<name> and returns the path.
std::filesystem::path write_config(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::path(VLA_TEST_TMP_DIR) / "base_test" / name;
  std::filesystem::create_directories(path.parent_path());
  vla::write_file_atomic(path, text);
  return path;
}

std::string load_error(const std::filesystem::path& path) {
  return bad_config_error([&] { vla::config::load<TrainConfig>(path); }, path.string());
}

TEST(ConfigBase, MappingsMergeAndListsReplace) {
  write_config("root.yaml",
               "name: root\nsteps: 5\noptim: {lr: 0.5, warmup_steps: 3}\nlora_ranks: [1, 2]\n");
  const auto path =
      write_config("round.yaml", "base: root.yaml\noptim: {lr: 0.25}\nlora_ranks: [7]\n");
  const auto cfg = vla::config::load<TrainConfig>(path, {"steps=9"});
  EXPECT_EQ(cfg.name, "root");                       // from the base
  EXPECT_EQ(cfg.steps, 9);                           // --set wins over both files
  EXPECT_DOUBLE_EQ(cfg.optim.lr, 0.25);              // the file wins over its base
  EXPECT_EQ(cfg.optim.warmup_steps, 3);              // a mapping merges key by key
  EXPECT_EQ(cfg.lora_ranks, std::vector<int>({7}));  // a list replaces the base's list
}

TEST(ConfigBase, ChainsResolveRelativeToEachFile) {
  write_config("grand.yaml", "name: grand\nema: true\n");
  write_config("sub/parent.yaml", "base: ../grand.yaml\nsteps: 4\n");
  const auto path = write_config("sub/deeper/child.yaml", "base: ../parent.yaml\nname: child\n");
  const auto cfg = vla::config::load<TrainConfig>(path);
  EXPECT_EQ(cfg.name, "child");
  EXPECT_TRUE(cfg.ema);
  EXPECT_EQ(cfg.steps, 4);
}

TEST(ConfigBase, BadBasesNameTheProblem) {
  write_config("loop_a.yaml", "base: loop_b.yaml\nsteps: 1\n");
  const auto loop = write_config("loop_b.yaml", "base: loop_a.yaml\n");
  EXPECT_NE(load_error(loop).find("loops"), std::string::npos) << load_error(loop);

  const auto missing = write_config("orphan.yaml", "base: nowhere.yaml\n");
  const std::string message = load_error(missing);
  EXPECT_NE(message.find("orphan.yaml"), std::string::npos) << message;
  EXPECT_NE(message.find("nowhere.yaml"), std::string::npos) << message;
  EXPECT_NE(message.find("does not exist"), std::string::npos) << message;

  const auto listed = write_config("listed.yaml", "base: [a.yaml]\n");
  EXPECT_NE(load_error(listed).find("expected a file name"), std::string::npos);

  // A base's own errors still name the key and the bad value.
  write_config("bad_root.yaml", "optim: {lr: -1}\n");
  const auto child = write_config("bad_child.yaml", "base: bad_root.yaml\nsteps: 2\n");
  EXPECT_NE(load_error(child).find("must be > 0"), std::string::npos);
}

TEST(ConfigBase, MergeLeavesItsInputsAlone) {
  const YAML::Node base = vla::config::parse_yaml("a: {b: 1, c: 2}\n", "base");
  const YAML::Node over = vla::config::parse_yaml("a: {c: 3}\n", "over");
  const YAML::Node merged = vla::config::merge_yaml(base, over);
  EXPECT_EQ(merged["a"]["b"].as<int>(), 1);
  EXPECT_EQ(merged["a"]["c"].as<int>(), 3);
  EXPECT_EQ(base["a"]["c"].as<int>(), 2);
  EXPECT_EQ(over["a"].size(), 1u);
}

}  // namespace
