#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>
#include <thread>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/data/episode_dataset.h"

namespace vla::data {
namespace {
namespace fs = std::filesystem;

using vla::testing::fresh_dir;

// A synthetic episode whose every value derives from its seed, so a reader can check it.
Episode synthetic_episode(std::uint64_t seed, int steps, int size = 16) {
  Rng rng(seed);
  Episode e;
  e.instruction = "Find the ball, episode " + std::to_string(seed) + ".";
  e.seed = seed;
  e.success = seed % 2 == 0;
  e.target = "ball";
  e.action_interface = "json";
  for (int t = 0; t < steps; ++t) {
    Image im(size, size, 3);
    for (auto& p : im.pixels) p = static_cast<std::uint8_t>(rng.uniform_int(0, 255));
    e.front.push_back(std::move(im));
    e.depth_mm.emplace_back(static_cast<std::size_t>(size) * size,
                            static_cast<std::uint16_t>(t * 100 + seed));
    e.states.push_back({rng.uniform(), rng.uniform(), rng.uniform(), 0.0, 0.0});
    e.actions.push_back({1.0, 0.0, rng.uniform(-1, 1)});
    e.action_texts.push_back(
        R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": false}})");
    e.rewards.push_back(t + 1 == steps ? 1.0 : 0.0);
    e.dones.push_back(t + 1 == steps ? 1 : 0);
  }
  return e;
}

void expect_same(const Episode& a, const Episode& b) {
  EXPECT_EQ(a.instruction, b.instruction);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.target, b.target);
  EXPECT_EQ(a.action_interface, b.action_interface);
  EXPECT_EQ(a.front, b.front);
  EXPECT_EQ(a.depth_mm, b.depth_mm);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.action_texts, b.action_texts);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(a.dones, b.dones);
}

TEST(EpisodeDataset, RoundTripAndRobomimicLayout) {
  const fs::path dir = fresh_dir("episodes_rt");
  {
    EpisodeWriter writer(dir, {{"env_name", "nav"}});
    for (std::uint64_t i = 0; i < 3; ++i) writer.append(synthetic_episode(100 + i, 4 + i));
    EXPECT_EQ(writer.num_episodes(), 3);
  }
  EpisodeReader reader(dir);
  ASSERT_EQ(reader.size(), 3);
  EXPECT_EQ(reader.env_args().at("env_name"), "nav");
  for (int i = 0; i < 3; ++i) expect_same(reader.read(i), synthetic_episode(100 + i, 4 + i));
  EXPECT_THROW(reader.read(3), vla::Error);

  // The schema through the plain HDF5 API, as any tool sees it via the index file.
  const hid_t file = H5Fopen((dir / kEpisodeIndexName).c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  for (const char* path : {"/data/demo_1/obs/front", "/data/demo_1/obs/front_depth",
                           "/data/demo_1/obs/state", "/data/demo_1/actions", "/data/demo_1/rewards",
                           "/data/demo_1/dones", "/data/demo_1/actions_text"}) {
    const hid_t set = H5Dopen2(file, path, H5P_DEFAULT);
    EXPECT_GE(set, 0) << path;
    if (set >= 0) H5Dclose(set);
  }
  const hid_t front = H5Dopen2(file, "/data/demo_1/obs/front", H5P_DEFAULT);
  const hid_t space = H5Dget_space(front);
  hsize_t dims[4] = {0, 0, 0, 0};
  ASSERT_EQ(H5Sget_simple_extent_ndims(space), 4);
  H5Sget_simple_extent_dims(space, dims, nullptr);
  EXPECT_EQ(dims[0], 5u);
  EXPECT_EQ(dims[1], 16u);
  EXPECT_EQ(dims[3], 3u);
  H5Sclose(space);
  H5Dclose(front);
  const hid_t demo = H5Gopen2(file, "/data/demo_1", H5P_DEFAULT);
  for (const char* attr : {"instruction", "seed", "success", "num_samples"}) {
    EXPECT_GT(H5Aexists(demo, attr), 0) << attr;
  }
  H5Gclose(demo);
  H5Fclose(file);
}

TEST(EpisodeDataset, RejectsInconsistentEpisodes) {
  Episode e = synthetic_episode(1, 3);
  e.rewards.pop_back();
  EpisodeWriter writer(fresh_dir("episodes_bad"), {});
  EXPECT_THROW(writer.append(e), vla::Error);
  EXPECT_EQ(writer.num_episodes(), 0);
}

// Crash safety: a child process appends episodes forever; the parent SIGKILLs it at varying
// moments. Every completed episode must read back intact, and a resumed writer must continue
// at the next index with no duplicates.
TEST(EpisodeDataset, SurvivesSigkillAndResumesWithoutDuplicates) {
  const fs::path dir = fresh_dir("episodes_kill");
  for (int round = 0; round < 4; ++round) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      try {
        EpisodeWriter writer(dir, {{"env_name", "synthetic"}});
        for (int i = writer.num_episodes();; ++i)
          writer.append(synthetic_episode(i, 3 + i % 4, 48));
      } catch (...) {
      }
      _exit(3);
    }
    // Once the writer is up (its index exists), kill it at a different moment each round,
    // usually in the middle of an append.
    for (int wait = 0; wait < 500 && !fs::exists(dir / kEpisodeIndexName); ++wait) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(40 + 37 * round));
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the writer child exited by itself";

    EpisodeReader reader(dir);
    for (int i = 0; i < reader.size(); ++i) {
      expect_same(reader.read(i), synthetic_episode(i, 3 + i % 4, 48));
    }
  }
  const int before = EpisodeReader(dir).size();
  EXPECT_GT(before, 0);
  {
    EpisodeWriter writer(dir, {{"env_name", "synthetic"}});  // resume
    EXPECT_GE(writer.num_episodes(), before);
    const int start = writer.num_episodes();
    writer.append(synthetic_episode(start, 3 + start % 4, 48));
  }
  EpisodeReader reader(dir);
  std::set<std::uint64_t> seeds;
  for (int i = 0; i < reader.size(); ++i) {
    const Episode e = reader.read(i);
    EXPECT_EQ(e.seed, static_cast<std::uint64_t>(i));
    EXPECT_TRUE(seeds.insert(e.seed).second);
  }
  for (const auto& entry : fs::directory_iterator(dir / kEpisodeDirName)) {
    EXPECT_NE(entry.path().extension(), ".tmp");
  }
}

}  // namespace
}  // namespace vla::data
