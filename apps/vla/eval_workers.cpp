#include "eval_workers.h"

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include "launch_ranks.h"
#include "vla/core/error.h"
#include "vla/train/distributed_env.h"

namespace vla::app {
namespace {

// argv as the kernel has it (NUL-separated), less the program name.
std::vector<std::string> own_arguments() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  std::string current;
  for (char c : all) {
    if (c != '\0') {
      current += c;
      continue;
    }
    args.push_back(current);
    current.clear();
  }
  if (!args.empty()) args.erase(args.begin());
  return args;
}

// `args` without `flag VALUE` / `flag=VALUE`.
std::vector<std::string> without(const std::vector<std::string>& args, const std::string& flag) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == flag) {
      ++i;  // and its value
      continue;
    }
    if (args[i].rfind(flag + "=", 0) == 0) continue;
    out.push_back(args[i]);
  }
  return out;
}

std::filesystem::path shard_json_path(const std::filesystem::path& dir, int k) {
  return dir / ("shard_" + std::to_string(k) + ".json");
}

}  // namespace

eval::EpisodeShard shard_from_environment() {
  const train::DistributedEnv env = train::read_distributed_env();
  return {env.rank, env.world_size};
}

void launch_eval_workers(int workers, int threads_per_worker) {
  std::vector<std::string> args = without(without(own_arguments(), "--workers"), "--threads");
  args.insert(args.end(), {"--threads", std::to_string(threads_per_worker), "--shard-only"});
  // Mesa's llvmpipe renders with a thread per core in every process; N workers rendering at once
  // would oversubscribe the cores they share (measured here: 2 workers 14-16 s with it, 12-14 s
  // without, for the same 36 episodes). A value the user set is kept.
  setenv("LP_NUM_THREADS", std::to_string(threads_per_worker).c_str(), /*overwrite=*/0);
  launch_ranks(workers, args);
}

std::filesystem::path shard_dir(const std::string& out) {
  return std::filesystem::path(out) / "shards";
}

void wait_for_shards(const std::filesystem::path& dir, int count, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    std::string missing;
    for (int k = 0; k < count; ++k) {
      if (!std::filesystem::exists(shard_json_path(dir, k))) {
        missing += (missing.empty() ? "" : ", ") + std::to_string(k);
      }
    }
    if (missing.empty()) return;
    if (std::chrono::steady_clock::now() > until) {
      throw Error(ErrorCategory::kIo, "closed-loop shards " + missing + " did not appear in " +
                                          dir.string() + " within " +
                                          std::to_string(static_cast<int>(timeout_s)) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

}  // namespace vla::app
