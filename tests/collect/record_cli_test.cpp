// `vla record` as a user runs it when the disk fills up, when a folder is resumed with other
// settings, and when the folder belongs to someone else: one clear line and exit 1, never a
// crash, a torn episode or a mixed dataset.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>

#include "tests/support/temp_dir.h"
#include "vla/data/episode_dataset.h"

namespace {

namespace fs = std::filesystem;

struct Outcome {
  int exit_code;  // -1 when killed by a signal
  int signal;     // the signal that killed it, or 0
  std::string output;
};

Outcome run(const std::string& command) {
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  EXPECT_NE(pipe, nullptr);
  std::string output;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int status = pclose(pipe);
  // A shell reports a child killed by signal N as exit status 128 + N.
  if (WIFEXITED(status) && WEXITSTATUS(status) > 128)
    return {-1, WEXITSTATUS(status) - 128, output};
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, WIFSIGNALED(status) ? WTERMSIG(status) : 0,
          output};
}

std::string vla(const std::string& args) {
  return std::string(VLA_BINARY) + " " + args;
}

using vla::testing::fresh_dir;

// The lines of `output` that are vla's error messages.
std::vector<std::string> error_lines(const std::string& output) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("vla: ", 0) == 0) lines.push_back(line);
  }
  return lines;
}

// Unmounts on scope exit, so a failing test leaves no mount behind.
struct Mount {
  fs::path at;
  bool mounted = false;
  ~Mount() {
    if (mounted) ::umount2(at.c_str(), MNT_DETACH);
  }
};

// The case: a 1 MB filesystem holds less than one 128x128 episode.
TEST(RecordCli, DiskFullExitsOneNamingTheFileAndResumesOnceSpaceIsFreed) {
  Mount small{fresh_dir("record_disk_full")};
  if (::mount("tmpfs", small.at.c_str(), "tmpfs", 0, "size=1m") != 0) {
    GTEST_SKIP() << "cannot mount a 1 MB tmpfs at " << small.at << " (" << std::strerror(errno)
                 << "): needs root with mount rights; the injected write faults of data_tests "
                    "cover the same paths";
  }
  small.mounted = true;
  const fs::path out = small.at / "ds";
  const std::string record =
      vla("record --task nav --episodes 2 --interface twist --out " + out.string());
  for (int attempt = 0; attempt < 2; ++attempt) {  // the re-run on a still-full disk is the same
    const Outcome full = run(record);
    EXPECT_EQ(full.signal, 0) << full.output;
    EXPECT_EQ(full.exit_code, 1) << full.output;
    const auto errors = error_lines(full.output);
    ASSERT_EQ(errors.size(), 1u) << full.output;
    EXPECT_NE(errors[0].find("cannot write '" + (out / "episodes" / "demo_0.hdf5").string() +
                             "': no space left on device"),
              std::string::npos)
        << full.output;
    EXPECT_EQ(full.output.find("HDF5-DIAG"), std::string::npos) << full.output;
    // No torn episode was renamed into place, and the index opens.
    EXPECT_FALSE(fs::exists(out / "episodes" / "demo_0.hdf5"));
    EXPECT_EQ(vla::data::EpisodeReader(out).size(), 0);
  }
  ASSERT_EQ(::mount("tmpfs", small.at.c_str(), "tmpfs", MS_REMOUNT, "size=64m"), 0)
      << std::strerror(errno);
  const Outcome resumed = run(record);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  const vla::data::EpisodeReader reader(out);
  ASSERT_EQ(reader.size(), 2);
  for (int i = 0; i < 2; ++i) EXPECT_GT(reader.read(i).num_samples(), 0u);
}

// The case: twist episodes, then JSON ones at another camera size into the same folder.
TEST(RecordCli, ResumeWithOtherSettingsIsRefusedNamingThem) {
  const fs::path out = fresh_dir("record_other_settings") / "ds";
  const std::string base = "record --task nav --episodes 1 --out " + out.string();
  ASSERT_EQ(run(vla(base + " --interface twist --width 32 --height 32")).exit_code, 0);
  const nlohmann::json before = vla::data::EpisodeReader(out).env_args();
  const Outcome other = run(vla("record --task nav --episodes 2 --out " + out.string() +
                                " --interface json --width 24 --height 16"));
  EXPECT_EQ(other.exit_code, 1) << other.output;
  const auto errors = error_lines(other.output);
  ASSERT_EQ(errors.size(), 1u) << other.output;
  EXPECT_NE(errors[0].find("action_interface = \"twist\" (this run: \"json\")"), std::string::npos)
      << other.output;
  EXPECT_NE(errors[0].find("env_kwargs.image_width = 32 (this run: 24)"), std::string::npos)
      << other.output;
  const vla::data::EpisodeReader after(out);
  EXPECT_EQ(after.size(), 1);
  EXPECT_EQ(after.env_args(), before);
}

// --setting NAME=VALUE reaches the world and is kept with the dataset: a resume with another
// value is refused naming it; a name the world does not take, or text that is not a number, is a
// usage error (exit 2) naming what is wrong, before anything is written.
TEST(RecordCli, WorldSettingsAreAppliedKeptAndChecked) {
  const fs::path out = fresh_dir("record_setting") / "ds";
  const std::string base = "record --task nav --interface twist --width 16 --height 16 --out " +
                           out.string() + " --episodes ";
  const Outcome first = run(vla(base + "1 --setting stop_radius_m=0.45"));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(vla::data::EpisodeReader(out).env_args()["env_kwargs"]["stop_radius_m"], 0.45);

  const Outcome other = run(vla(base + "2 --setting stop_radius_m=0.7"));
  EXPECT_EQ(other.exit_code, 1) << other.output;
  EXPECT_NE(other.output.find("env_kwargs.stop_radius_m = 0.45 (this run: 0.7)"), std::string::npos)
      << other.output;
  EXPECT_EQ(vla::data::EpisodeReader(out).size(), 1);

  const fs::path none = fresh_dir("record_setting_bad") / "ds";
  const std::string bad = "record --task nav --episodes 1 --out " + none.string() + " --setting ";
  const Outcome unknown = run(vla(bad + "stop_radius=0.5"));
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("'stop_radius'; known: max_command_steps, stop_radius_m"),
            std::string::npos)
      << unknown.output;
  const Outcome text = run(vla(bad + "stop_radius_m=near"));
  EXPECT_EQ(text.exit_code, 2) << text.output;
  EXPECT_NE(text.output.find("'stop_radius_m=near' is not NAME=NUMBER"), std::string::npos)
      << text.output;
  EXPECT_FALSE(fs::exists(none)) << "nothing is written before the settings are checked";
}

// Sets every file under `dir` to `files` and every folder (`dir` too) to `folders`.
void set_permissions(const fs::path& dir, fs::perms files, fs::perms folders) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    fs::permissions(e.path(), e.is_directory() ? folders : files);
  }
  fs::permissions(dir, folders);
}

// A folder this user may not read or write: the message says "permission denied". Root reads
// and writes everything, so as root the binary runs as nobody (setpriv).
TEST(RecordCli, PermissionDeniedResumeSaysSo) {
  std::string as_user;
  if (::geteuid() == 0) {
    if (run("setpriv --version").exit_code != 0) GTEST_SKIP() << "root without setpriv";
    as_user = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
  }
  const fs::path parent = fresh_dir("record_permission");
  fs::permissions(parent, fs::perms::all);  // nobody must reach the folder inside
  const fs::path out = parent / "ds";
  const std::string options = " --interface twist --width 16 --height 16 --out " + out.string();
  ASSERT_EQ(run(vla("record --task nav --episodes 1" + options)).exit_code, 0);
  const std::string resume = as_user + vla("record --task nav --episodes 2" + options);
  const fs::perms read_only_folder = fs::perms::owner_read | fs::perms::owner_exec |
                                     fs::perms::group_read | fs::perms::group_exec |
                                     fs::perms::others_read | fs::perms::others_exec;
  // Unreadable files (another user's recording).
  set_permissions(out, fs::perms::none, read_only_folder);
  Outcome denied = run(resume);
  EXPECT_EQ(denied.exit_code, 1) << denied.output;
  auto errors = error_lines(denied.output);
  ASSERT_EQ(errors.size(), 1u) << denied.output;
  EXPECT_NE(errors[0].find("permission denied"), std::string::npos) << denied.output;
  EXPECT_EQ(errors[0].find("cannot open"), std::string::npos) << denied.output;
  // Readable but not writable (a read-only share): the first write says so too.
  const fs::perms readable = fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read;
  set_permissions(out, readable, read_only_folder);
  denied = run(resume);
  EXPECT_EQ(denied.exit_code, 1) << denied.output;
  errors = error_lines(denied.output);
  ASSERT_EQ(errors.size(), 1u) << denied.output;
  EXPECT_NE(errors[0].find("permission denied"), std::string::npos) << denied.output;
  set_permissions(out, fs::perms::owner_read | fs::perms::owner_write, fs::perms::owner_all);
  EXPECT_EQ(vla::data::EpisodeReader(out).size(), 1);  // nothing was lost
}

}  // namespace
