// The shipped recipes (configs/) and the experiment chains (configs/experiments/NAME/, run by
// scripts/reproduce): every YAML loads and validates through the real loader, the top level holds
// one recipe per world × head, and each chain's commands (its --dry-run) only read what an earlier
// step made: a moved config, a renamed `base:`, or an `init` naming a checkpoint no step writes
// fails here instead of hours into a run.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "vla/core/config.h"
#include "vla/train/audio_alignment.h"
#include "vla/train/rl/rl_recipe.h"
#include "vla/train/train_config.h"

namespace vla::train {
namespace {

namespace fs = std::filesystem;

const fs::path kRepo = fs::path(VLA_TEST_DATA_DIR) / "../..";
const fs::path kConfigs = kRepo / "configs";

struct ReproduceRun {
  int status = -1;
  std::string output;  // stdout and stderr
};

ReproduceRun run_reproduce(const std::string& args) {
  const std::string cmd = (kRepo / "scripts/reproduce").string() + " " + args + " 2>&1";
  ReproduceRun r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int raw = ::pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

std::vector<std::string> split_words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// The value after `flag` in words, or "".
std::string flag_value(const std::vector<std::string>& words, const std::string& flag) {
  for (std::size_t i = 0; i + 1 < words.size(); ++i) {
    if (words[i] == flag) return words[i + 1];
  }
  return "";
}

std::string checkpoint_of(const TrainConfig& c) {
  char step[32];
  std::snprintf(step, sizeof step, "step_%06lld", static_cast<long long>(c.total_steps()));
  return c.out + "/checkpoints/" + step;
}

std::vector<std::string> chain_names() {
  const ReproduceRun list = run_reproduce("--list");
  EXPECT_EQ(list.status, 0) << list.output;
  std::vector<std::string> names;
  for (const auto& line : lines_of(list.output)) {
    const auto words = split_words(line);
    if (!words.empty()) names.push_back(words[0]);
  }
  return names;
}

TEST(Recipes, EveryYamlUnderConfigsLoadsAndValidates) {
  int count = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kConfigs)) {
    if (entry.path().extension() != ".yaml") continue;
    if (entry.path().parent_path().filename() == "audio") continue;  // `vla audio` recipes
    if (vla::train::rl::is_rl_recipe(entry.path())) {  // PPO recipes (configs/loco_lmo.yaml)
      EXPECT_NO_THROW(vla::train::rl::load_rl_recipe(entry.path())) << entry.path();
    } else {
      EXPECT_NO_THROW(load_train_config(entry.path().string(), {})) << entry.path();
    }
    ++count;
  }
  EXPECT_GE(count, 20);
}

// configs/ holds <world>[_<task>]_<head>.yaml training recipes, <world>_<rl task>.yaml
// reinforcement-learning recipes (loco's low-level controller and its baseline), the `vla
// audio` recipes under audio/, and experiment chains under experiments/.
TEST(Recipes, TopLevelHoldsOneRecipePerWorldAndHead) {
  const std::regex recipe(
      "(nav|tabletop)(_[a-z]+)?_(flow|diffusion|tokens|json)\\.yaml|loco_(lmo|velocity)\\.yaml");
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(kConfigs)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory()) {
      EXPECT_TRUE(name == "experiments" || name == "audio")
          << "a folder in configs/ that is not experiments/ or audio/: " << name;
      continue;
    }
    EXPECT_TRUE(std::regex_match(name, recipe)) << name << " is not a <world>_<head>.yaml recipe";
    names.insert(name);
  }
  for (const char* kept : {"nav_flow.yaml", "nav_diffusion.yaml", "nav_tokens.yaml",
                           "nav_json.yaml", "tabletop_flow.yaml"}) {
    EXPECT_EQ(names.count(kept), 1u) << kept;
  }
}

TEST(Recipes, ReproduceNamesAnUnknownChain) {
  const ReproduceRun r = run_reproduce("no_such_chain --dry-run");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no_such_chain"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nav_demo"), std::string::npos) << "the message lists the chains";
}

// Walks a chain's --dry-run as the run would: every path a step reads (data sets, `init`,
// `transfer.from`, the policies that drive or are evaluated) must exist in the repository's
// configs or be made by an earlier step, a `needs` line or a `shipped` copy. Returns the configs.
std::set<fs::path> check_chain(const std::string& name) {
  const ReproduceRun dry = run_reproduce(name + " --dry-run --out OUT");
  EXPECT_EQ(dry.status, 0) << dry.output;
  std::set<std::string> made;
  auto available = [&](const std::string& p) {
    for (const auto& m : made) {
      if (p == m || p.rfind(m + "/", 0) == 0) return true;
    }
    return false;
  };
  auto expect_made = [&](const std::string& p, const std::string& what, const std::string& line) {
    EXPECT_TRUE(available(p)) << name << ": " << what << " '" << p
                              << "' is not made by an earlier step: " << line;
  };
  std::set<fs::path> configs;
  int steps = 0;
  for (std::string line : lines_of(dry.output)) {
    const std::smatch m = [&] {
      std::smatch s;
      std::regex_search(line, s, std::regex("^# \\[\\d+/\\d+\\] (needs|shipped) ([^(:]*)"));
      return s;
    }();
    if (!m.empty()) {
      for (const auto& p : split_words(m[2].str())) made.insert(p);
      ++steps;
      continue;
    }
    if (line.empty() || line[0] == '#' || line.rfind("cd ", 0) == 0) continue;
    line = line.substr(0, line.find("  # ["));
    const auto words = split_words(line);
    if (words.size() < 2) {
      ADD_FAILURE() << name << ": a step without arguments: " << line;
      continue;
    }
    ++steps;
    const bool vla = fs::path(words[0]).filename() == "vla";
    if (vla && words[1] == "record") {
      const std::string driver = flag_value(words, "--dagger-policy");
      if (!driver.empty()) expect_made(driver, "--dagger-policy", line);
      const std::string out = flag_value(words, "--out");
      EXPECT_FALSE(out.empty()) << line;
      made.insert(out);
    } else if (vla && words[1] == "train") {
      const fs::path config = flag_value(words, "--config");
      EXPECT_TRUE(fs::exists(config)) << name << ": " << config << " does not exist";
      if (!fs::exists(config)) continue;
      configs.insert(fs::canonical(config));
      if (vla::train::rl::is_rl_recipe(config)) {  // PPO on a world's task: reads no data
        const auto r = vla::train::rl::load_rl_recipe(config);
        EXPECT_FALSE(r.out.empty()) << config << ": a chain's recipe names its run directory";
        made.insert(r.out);
        continue;
      }
      const TrainConfig c = load_train_config(config.string(), {});
      for (const auto& stage : c.resolved_stages()) {
        for (const auto& source : stage.data) expect_made(source.path, "data", line);
      }
      if (!c.init.empty()) expect_made(c.init, "init", line);
      if (!c.transfer.from.empty()) expect_made(c.transfer.from, "transfer.from", line);
      if (!c.tokenizer.path.empty()) expect_made(c.tokenizer.path, "tokenizer.path", line);
      EXPECT_FALSE(c.out.empty()) << config << ": a chain's recipe names its run directory";
      made.insert(checkpoint_of(c));
    } else if (vla && words[1] == "sounds") {
      const std::string bank = flag_value(words, "--speech-bank");
      if (!bank.empty()) expect_made(bank, "--speech-bank", line);
      made.insert(flag_value(words, "--out"));
    } else if (vla && words.size() > 2 && words[1] == "audio") {
      // `vla audio pretrain|align`: the recipe exists; align reads the encoder it names.
      const fs::path config = flag_value(words, "--config");
      EXPECT_TRUE(fs::exists(config)) << name << ": " << config << " does not exist";
      if (words[2] == "align" && fs::exists(config)) {
        expect_made(config::load<AudioAlignConfig>(config).encoder, "encoder", line);
      }
      made.insert(flag_value(words, "--out"));
    } else if (vla && words[1] == "eval") {
      for (const char* flag : {"--policy", "--offline", "--qa"}) {
        const std::string p = flag_value(words, flag);
        if (!p.empty()) expect_made(p, flag, line);
      }
    } else if (words[0] == "cp") {
      for (std::size_t i = 1; i + 1 < words.size(); ++i) expect_made(words[i], "cp source", line);
      std::string dest = words.back();
      while (dest.size() > 1 && dest.back() == '/') dest.pop_back();
      made.insert(dest);
    } else if (words[0] != "mkdir") {
      ADD_FAILURE() << name << ": a step this test cannot follow: " << line;
    }
  }
  EXPECT_GE(steps, 2) << dry.output;
  return configs;
}

TEST(Recipes, NavDemoChainReadsOnlyWhatItsEarlierStepsMake) {
  const std::set<fs::path> configs = check_chain("nav_demo");
  // Behaviour cloning and the seven DAgger rounds.
  EXPECT_EQ(configs.size(), 8u);
  EXPECT_EQ(configs.count(fs::canonical(kConfigs / "nav_flow.yaml")), 1u);
  EXPECT_EQ(configs.count(fs::canonical(kConfigs / "experiments/nav_demo/nav_flow_dagger7.yaml")),
            1u);
}

// Every chain is followable, and every YAML in a chain's folder is one of its steps (no recipe
// left behind that no script runs) next to the README that says what it reproduces.
TEST(Recipes, EveryChainRunsEveryRecipeInItsFolder) {
  const std::vector<std::string> names = chain_names();
  std::set<std::string> listed(names.begin(), names.end());
  for (const auto& entry : fs::directory_iterator(kConfigs / "experiments")) {
    const std::string name = entry.path().filename().string();
    ASSERT_TRUE(entry.is_directory()) << entry.path();
    EXPECT_TRUE(fs::exists(entry.path() / "README.md")) << name;
    EXPECT_EQ(listed.count(name), 1u) << name << " has no commands.txt (scripts/reproduce --list)";
    const std::set<fs::path> used = check_chain(name);
    for (const auto& file : fs::directory_iterator(entry.path())) {
      if (file.path().extension() != ".yaml") continue;
      EXPECT_EQ(used.count(fs::canonical(file.path())), 1u)
          << file.path() << " is not trained by scripts/reproduce " << name;
    }
  }
  EXPECT_GE(listed.size(), 5u);
}

}  // namespace
}  // namespace vla::train
