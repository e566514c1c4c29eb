// EpisodeClaims across real processes: four forked workers walk a 60-episode plan through
// claims() at once; every plan index is run by exactly one of them, the finished counter ends
// at 60, and a worker that is slow on its episodes gets fewer of them (the point of handing
// them out instead of a fixed share). A file that EpisodeClaims did not make is an I/O error.
#include "vla/eval/episode_claims.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "vla/core/error.h"

namespace vla::eval {
namespace {

namespace fs = std::filesystem;

// Named by the test process's id, taken once: forked children share it.
fs::path scratch(const std::string& name) {
  static const fs::path dir =
      fs::temp_directory_path() / ("vla_claims_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

TEST(EpisodeClaims, EveryPlanIndexGoesToExactlyOneProcess) {
  constexpr int kPlan = 60, kWorkers = 4;
  const fs::path file = scratch("claims");
  EpisodeClaims::create(file);
  std::vector<pid_t> children;
  for (int w = 0; w < kWorkers; ++w) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 0;
      try {
        EpisodeClaims claims(file);
        std::ofstream out(scratch("ran_" + std::to_string(w)));
        for (int i = 0; i < kPlan; ++i) {
          if (!claims.claims(i)) continue;
          // Worker 0 is slow: each of its episodes takes five times as long.
          std::this_thread::sleep_for(std::chrono::milliseconds(w == 0 ? 10 : 2));
          out << i << "\n";
          claims.finished();
        }
      } catch (...) {
        code = 1;
      }
      ::_exit(code);
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  std::multiset<int> ran;
  std::vector<int> per_worker;
  for (int w = 0; w < kWorkers; ++w) {
    std::ifstream in(scratch("ran_" + std::to_string(w)));
    int n = 0;
    for (int i; in >> i;) ran.insert(i), ++n;
    per_worker.push_back(n);
  }
  ASSERT_EQ(ran.size(), static_cast<std::size_t>(kPlan));
  for (int i = 0; i < kPlan; ++i) EXPECT_EQ(ran.count(i), 1u) << "plan index " << i;
  EXPECT_LT(per_worker[0], kPlan / kWorkers) << "the slow worker took a full share";
  EpisodeClaims claims(file);
  EXPECT_EQ(claims.finished(), kPlan + 1);  // everyone's 60, plus this one
  EXPECT_GE(claims.next(), kPlan);          // every index below the plan is taken
  fs::remove_all(file.parent_path());
}

TEST(EpisodeClaims, AFileItDidNotMakeIsAnIoErrorNamingIt) {
  const fs::path missing = scratch("missing");
  try {
    EpisodeClaims claims(missing);
    FAIL() << "opened a missing file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  const fs::path empty = scratch("empty");
  std::ofstream(empty).flush();
  EpisodeClaims claims(empty);
  EXPECT_THROW(claims.next(), Error);
  fs::remove_all(missing.parent_path());
}

}  // namespace
}  // namespace vla::eval
