// A full disk under every writer: the write fails with an error naming the file and "no space
// left on device", nothing torn is left under a final name (nor any temporary), what was
// completed stays readable, and the same call resumes into a complete dataset once writes work.
#include "vla/core/write_fault.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <filesystem>
#include <string>

#include "tests/support/temp_dir.h"
#include "vla/collect/episode_recorder.h"
#include "vla/collect/frame_recorder.h"
#include "vla/collect/qa_recorder.h"
#include "vla/core/error.h"
#include "vla/core/file_append.h"
#include "vla/core/file_io.h"
#include "vla/data/episode_dataset.h"
#include "vla/data/qa_dataset.h"
#include "vla/runtime/episode_log.h"
#include "vla/sim/registry.h"

namespace vla {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;

// Every file under `dir` whose name marks it as a temporary.
std::vector<fs::path> temporaries(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp") != std::string::npos) out.push_back(e.path());
  }
  return out;
}

// The vla::Error `f` throws; fails the test when it throws none.
Error error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no vla::Error thrown";
  return Error(ErrorCategory::kInternal, "<no error>");
}

WriteFault fail_writes_to(const std::string& file_name) {
  return [file_name](const fs::path& target, WriteStep, std::size_t) {
    return target.filename() == file_name ? ENOSPC : 0;
  };
}

collect::EpisodeRecorderOptions tiny_episodes(int n) {
  collect::EpisodeRecorderOptions o;
  o.episodes = n;
  o.seed = 3;
  o.action_interface = sim::ActionInterface::kTwist;
  o.env.image_width = 16;
  o.env.image_height = 16;
  o.env.max_steps = 40;
  return o;
}

void expect_same_episodes(const fs::path& a, const fs::path& b) {
  const data::EpisodeReader ra(a), rb(b);
  ASSERT_EQ(ra.size(), rb.size());
  for (int i = 0; i < ra.size(); ++i) {
    const data::Episode ea = ra.read(i), eb = rb.read(i);
    EXPECT_EQ(ea.seed, eb.seed) << i;
    EXPECT_EQ(ea.actions, eb.actions) << i;
    EXPECT_EQ(ea.states, eb.states) << i;
    ASSERT_EQ(ea.front.size(), eb.front.size()) << i;
    for (std::size_t t = 0; t < ea.front.size(); ++t)
      EXPECT_EQ(ea.front[t].pixels, eb.front[t].pixels);
  }
}

TEST(WriteFault, AtomicWriteKeepsTheOldFileAndNamesTheTarget) {
  const fs::path dir = fresh_dir("fault_atomic");
  write_file_atomic(dir / "f.txt", "old");
  {
    ScopedWriteFault full(disk_full_after(2));
    const Error e = error_of([&] { write_file_atomic(dir / "f.txt", "new contents"); });
    EXPECT_EQ(e.category(), ErrorCategory::kIo);
    EXPECT_EQ(std::string(e.what()),
              "cannot write '" + (dir / "f.txt").string() + "': no space left on device");
  }
  EXPECT_EQ(read_file(dir / "f.txt"), "old");
  EXPECT_TRUE(temporaries(dir).empty());
  {
    ScopedWriteFault broken([](const fs::path&, WriteStep step, std::size_t) {
      return step == WriteStep::kSync ? EIO : 0;
    });
    EXPECT_NE(std::string(error_of([&] { write_file_atomic(dir / "f.txt", "x"); }).what())
                  .find("input/output error"),
              std::string::npos);
  }
  EXPECT_EQ(read_file(dir / "f.txt"), "old");
  EXPECT_TRUE(temporaries(dir).empty());
}

TEST(WriteFault, FailedAppendLeavesTheFileAsItWas) {
  const fs::path path = fresh_dir("fault_append") / "rows.csv";
  append_file_durably(path, "a,b\n");
  {
    ScopedWriteFault full(disk_full_after(0));
    const Error e = error_of([&] { append_file_durably(path, "c,d\n"); });
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no space left on device"), std::string::npos);
  }
  EXPECT_EQ(read_file(path), "a,b\n");
  append_file_durably(path, "c,d\n");
  EXPECT_EQ(read_file(path), "a,b\nc,d\n");
}

// The disk fills at every point of a recording in turn (the index, an episode, between them):
// each time the completed episodes stay readable through the index, and a re-run completes the
// dataset exactly as an uninterrupted run records it.
TEST(WriteFault, EpisodesKeepWhatWasCompletedAndResume) {
  const fs::path whole = fresh_dir("fault_episodes_whole");
  ASSERT_EQ(collect::record_episodes(whole, sim::find_world("nav"), tiny_episodes(3)), 3);
  const auto demo0 = fs::file_size(whole / data::kEpisodeDirName / "demo_0.hdf5");
  const auto index = fs::file_size(whole / data::kEpisodeIndexName);
  for (const std::size_t free_bytes : {std::size_t{0}, index + 10, index + demo0 + 10,
                                       2 * index + demo0 + 10, 3 * index + 2 * demo0}) {
    SCOPED_TRACE("free bytes " + std::to_string(free_bytes));
    const fs::path dir = fresh_dir("fault_episodes");
    {
      ScopedWriteFault full(disk_full_after(free_bytes));
      const Error e = error_of(
          [&] { collect::record_episodes(dir, sim::find_world("nav"), tiny_episodes(3)); });
      EXPECT_EQ(e.category(), ErrorCategory::kIo);
      EXPECT_NE(std::string(e.what()).find("no space left on device"), std::string::npos);
      EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
    }
    EXPECT_TRUE(temporaries(dir).empty());
    // Every episode file on disk is whole (the writer reopens each one to count them).
    int on_disk = 0;
    while (fs::exists(dir / data::kEpisodeDirName / ("demo_" + std::to_string(on_disk) + ".hdf5")))
      ++on_disk;
    if (on_disk > 0) {
      data::EpisodeWriter reopened(dir, data::EpisodeReader(dir).env_args());
      EXPECT_EQ(reopened.num_episodes(), on_disk);
      const data::EpisodeReader reader(dir);
      ASSERT_EQ(reader.size(), on_disk);
      for (int i = 0; i < on_disk; ++i) EXPECT_NO_THROW(reader.read(i));
    }
    ASSERT_EQ(collect::record_episodes(dir, sim::find_world("nav"), tiny_episodes(3)), 3);
    expect_same_episodes(whole, dir);
  }
}

TEST(WriteFault, EpisodeLogKeepsTheDatasetConsistent) {
  const fs::path dir = fresh_dir("fault_episode_log");
  runtime::EpisodeLog log(dir, {{"env_name", "nav"}});
  auto one_episode = [&](std::uint64_t seed) {
    log.begin(seed, "ball", "twist", 2);
    for (int t = 0; t < 5; ++t) {
      runtime::LoggedStep s;
      s.time_s = 0.1 * t;
      s.state = {1.0, 2.0, 3.0};
      s.action = {0.1, 0.2};
      s.frame = Image(8, 8, 3);
      log.record(std::move(s));
    }
  };
  one_episode(1);
  {
    ScopedWriteFault full(fail_writes_to("demo_0.hdf5"));
    EXPECT_EQ(log.end(true), -1);  // logged as an error; the run goes on
  }
  EXPECT_EQ(log.episodes_written(), 0);
  EXPECT_FALSE(fs::exists(dir / data::kEpisodeDirName / "demo_0.hdf5"));
  EXPECT_TRUE(temporaries(dir).empty());
  one_episode(2);
  EXPECT_EQ(log.end(true), 0);
  const data::EpisodeReader reader(dir);
  ASSERT_EQ(reader.size(), 1);
  EXPECT_EQ(reader.read(0).seed, 2u);
}

TEST(WriteFault, FramesLeaveNoTornImageOrLabels) {
  collect::FrameRecorderOptions o;
  o.targets = {"ball"};
  o.frames = 7;  // Table 4.1 proportions
  o.seed = 5;
  o.env.image_width = 16;
  o.env.image_height = 16;
  const fs::path whole = fresh_dir("fault_frames_whole");
  collect::record_frame_dataset(whole, sim::find_world("nav"), o);
  const fs::path dir = fresh_dir("fault_frames");
  {
    ScopedWriteFault full(disk_full_after(3 * fs::file_size(whole / data::kFrameCsvName)));
    const Error e =
        error_of([&] { collect::record_frame_dataset(dir, sim::find_world("nav"), o); });
    EXPECT_NE(std::string(e.what()).find("no space left on device"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(".png"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / data::kFrameCsvName));  // the labels are written last
  EXPECT_TRUE(temporaries(dir).empty());
  for (const auto& e : fs::directory_iterator(dir / data::kFrameImageDir)) {
    EXPECT_EQ(read_file(e.path()), read_file(whole / data::kFrameImageDir / e.path().filename()));
  }
  collect::record_frame_dataset(dir, sim::find_world("nav"), o);
  EXPECT_EQ(read_file(dir / data::kFrameCsvName), read_file(whole / data::kFrameCsvName));
}

TEST(WriteFault, QaRowsStayWholeAndResume) {
  collect::QaRecorderOptions o;
  o.examples = 9;
  o.questions_per_image = 3;
  o.seed = 5;
  o.env.image_width = 16;
  o.env.image_height = 16;
  const fs::path whole = fresh_dir("fault_qa_whole");
  ASSERT_EQ(collect::record_qa_dataset(whole, sim::find_world("nav"), o), 9);
  const fs::path dir = fresh_dir("fault_qa");
  // The second scene's rows cannot be appended: the first scene's stay, nothing partial.
  int appends = 0;
  {
    ScopedWriteFault full([&](const fs::path& target, WriteStep step, std::size_t) {
      if (target.filename() != data::kQaCsvName || step != WriteStep::kWrite) return 0;
      return ++appends >= 3 ? ENOSPC : 0;  // the header, scene 0's rows, then full
    });
    const Error e = error_of([&] { collect::record_qa_dataset(dir, sim::find_world("nav"), o); });
    EXPECT_NE(std::string(e.what()).find((dir / data::kQaCsvName).string()), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("no space left on device"), std::string::npos);
  }
  EXPECT_EQ(data::read_qa_csv(dir / data::kQaCsvName).size(), 3u);
  EXPECT_TRUE(temporaries(dir).empty());
  ASSERT_EQ(collect::record_qa_dataset(dir, sim::find_world("nav"), o), 9);
  EXPECT_EQ(read_file(dir / data::kQaCsvName), read_file(whole / data::kQaCsvName));
}

}  // namespace
}  // namespace vla
