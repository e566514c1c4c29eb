// Data-parallel training through the real `vla` binary (docs/distributed.md): two ranks of B
// examples train the same weights as one process of 2B, so do four behind a simulated slow
// network (VLA_DIST_DELAY_MS) that report their communication share, a 2-rank run killed and
// resumed ends
// bit-identical to an uninterrupted one, a rank that dies makes the others fail fast (with and
// without the --nproc launcher), and bad launch variables are errors naming the variable.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "fixtures.h"
#include "vla/core/safetensors_torch.h"
#include "vla/train/checkpoint.h"

extern char** environ;

namespace vla::train {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using vla::testing::fresh_dir;

#if __has_include(<gloo/algorithm.h>)
constexpr bool kHaveGloo = true;
#else
constexpr bool kHaveGloo = false;
#endif

// A `vla` process with its stdout + stderr in `log`.
struct Child {
  pid_t pid = -1;
  fs::path log;
};

Child spawn(const std::vector<std::string>& args, const std::vector<std::string>& extra_env,
            const fs::path& log) {
  std::vector<std::string> argv_s{VLA_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<std::string> env_s;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string v = *e;
    bool ours = false;
    for (const char* k : {"RANK=", "WORLD_SIZE=", "LOCAL_RANK=", "MASTER_ADDR=", "MASTER_PORT=",
                          "VLA_DIST_DELAY_MS="})
      ours = ours || v.rfind(k, 0) == 0;
    if (!ours) env_s.push_back(v);
  }
  env_s.insert(env_s.end(), extra_env.begin(), extra_env.end());
  auto c_strings = [](std::vector<std::string>& v) {
    std::vector<char*> out;
    for (auto& s : v) out.push_back(s.data());
    out.push_back(nullptr);
    return out;
  };
  std::vector<char*> argv = c_strings(argv_s), envp = c_strings(env_s);
  const std::string log_s = log.string();
  const pid_t pid = fork();
  if (pid == 0) {  // exec at once: only async-signal-safe calls after fork
    const int fd = open(log_s.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  return {pid, log};
}

// The wait status, or nullopt (after SIGKILL) when it is still running after `limit`.
std::optional<int> wait_for(pid_t pid, std::chrono::seconds limit) {
  const auto end = Clock::now() + limit;
  int status = 0;
  while (Clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return std::nullopt;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `vla train <args>` to the end; expects exit 0 and returns the output.
std::string train(const std::vector<std::string>& args, const fs::path& log,
                  const std::vector<std::string>& extra_env = {}) {
  std::vector<std::string> all{"train"};
  all.insert(all.end(), args.begin(), args.end());
  const Child c = spawn(all, extra_env, log);
  const auto status = wait_for(c.pid, std::chrono::seconds(240));
  const std::string out = read_text(log);
  EXPECT_TRUE(status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << out;
  return out;
}

std::vector<std::string> recipe(const fs::path& episodes, std::vector<std::string> sets) {
  std::vector<std::string> args{"--config", testing::data_file("tiny_flow.yaml").string(),
                                "--quiet", "--set", "data.path=" + episodes.string()};
  for (auto& s : sets) args.insert(args.end(), {"--set", s});
  return args;
}

std::vector<std::string> plus(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::map<std::string, torch::Tensor> tensors_of(const fs::path& file) {
  auto t = safetensors::load(file);
  for (auto& [n, v] : t) v = v.clone();
  return t;
}

// The largest |a - b| over the tensors both hold (which must be the same names).
double max_abs_diff(const fs::path& a, const fs::path& b) {
  const auto ta = tensors_of(a), tb = tensors_of(b);
  EXPECT_EQ(ta.size(), tb.size());
  double worst = 0;
  for (const auto& [name, t] : ta) {
    if (!tb.count(name)) {
      ADD_FAILURE() << name << " missing in " << b;
      continue;
    }
    worst = std::max(
        worst,
        (t.to(torch::kFloat64) - tb.at(name).to(torch::kFloat64)).abs().max().item<double>());
  }
  return worst;
}

std::vector<std::pair<std::int64_t, double>> losses(const fs::path& run) {
  std::vector<std::pair<std::int64_t, double>> out;
  std::ifstream in(run / "metrics.jsonl");
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    out.emplace_back(j.at("step").get<std::int64_t>(),
                     j.contains("loss") ? j["loss"].get<double>() : j["val_loss"].get<double>());
  }
  return out;
}

// The comm_share of every training line (NaN where a line has none).
std::vector<double> comm_shares(const fs::path& run) {
  std::vector<double> out;
  std::ifstream in(run / "metrics.jsonl");
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    if (!j.contains("loss")) continue;
    out.push_back(j.contains("comm_share") ? j["comm_share"].get<double>()
                                           : std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

std::vector<double> grad_norms(const fs::path& run) {
  std::vector<double> out;
  std::ifstream in(run / "metrics.jsonl");
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("grad_norm")) out.push_back(j["grad_norm"].get<double>());
  }
  return out;
}

fs::path checkpoint_file(const fs::path& run, const char* step, const char* file) {
  return run / "checkpoints" / step / file;
}

TEST(DataParallel, TwoRanksOfBTrainTheWeightsOfOneRankOf2B) {
  if (!kHaveGloo) GTEST_SKIP() << "built without the Gloo headers (libgloo-dev)";
  const fs::path dir = fresh_dir("dp_equal");
  testing::record_twist_episodes(dir / "episodes", 3);
  // The token head's loss draws no noise, so the two layouts see the same computation up to
  // float summation order; augmentation and grad_accum 2 exercise the per-position streams and
  // the reduce-on-the-last-micro-batch path. optim.eps 1e-6 (not 1e-8): some gradients are zero
  // in exact arithmetic (attention key biases) and float noise in practice, which AdamW with a
  // tiny eps scales up to whole lr-sized steps; with 1e-6 the runs agree to ~3e-7, while the
  // one-process-of-B control below ends 2e-2 away.
  const auto base =
      recipe(dir / "episodes", {"policy.head=token", "steps=8", "grad_accum=2", "optim.eps=1e-6",
                                "log_every=1", "eval_every=4", "checkpoint_every=0",
                                "data.augment.shift_px=1", "data.augment.brightness=0.1"});
  train(plus(base, {"--set", "batch_size=4", "--out", (dir / "one").string()}), dir / "one.log");
  // 16 KiB buckets: the 240 KB of gradients go in 13, launched from the hooks mid-backward.
  const std::string two =
      train(plus(base, {"--set", "batch_size=2", "--nproc", "2", "--dist-bucket-mb", "0.016",
                        "--out", (dir / "two").string()}),
            dir / "two.log");
  train(plus(base, {"--set", "batch_size=2", "--out", (dir / "half").string()}), dir / "half.log");
  EXPECT_NE(two.find("data parallel: 8 examples per optimizer step = batch_size 2 per rank × "
                     "grad_accum 2 × 2 ranks"),
            std::string::npos)
      << two;
  EXPECT_NE(two.find("gradients all-reduced in 13 bucket(s)"), std::string::npos) << two;
  EXPECT_NE(two.find("of 13 gradient buckets launched during backward"), std::string::npos);
  EXPECT_EQ(two.find(" 0 of 13 gradient buckets"), std::string::npos) << "no overlap:\n" << two;
  const char* model = "model.safetensors";
  // Stated tolerance: float32 weights after 8 AdamW steps agree to 1e-5.
  const double diff = max_abs_diff(checkpoint_file(dir / "one", "step_000008", model),
                                   checkpoint_file(dir / "two", "step_000008", model));
  EXPECT_LT(diff, 1e-5);
  // The control: one process of B alone ends measurably elsewhere, so the match is not trivial.
  EXPECT_GT(max_abs_diff(checkpoint_file(dir / "half", "step_000008", model),
                         checkpoint_file(dir / "two", "step_000008", model)),
            1e-3);
  // Rank 0 alone wrote metrics.jsonl: one line per step and validation, the global loss and
  // gradient norm (a sum where the mean belongs would double it, which AdamW alone would hide).
  const auto l1 = losses(dir / "one"), l2 = losses(dir / "two");
  ASSERT_EQ(l1.size(), l2.size());
  for (std::size_t i = 0; i < l1.size(); ++i) {
    EXPECT_EQ(l1[i].first, l2[i].first);
    EXPECT_NEAR(l1[i].second, l2[i].second, 1e-4) << "line " << i;
  }
  const auto g1 = grad_norms(dir / "one"), g2 = grad_norms(dir / "two");
  ASSERT_EQ(g1.size(), 8u);
  ASSERT_EQ(g1.size(), g2.size());
  for (std::size_t i = 0; i < g1.size(); ++i) EXPECT_NEAR(g1[i], g2[i], 1e-4 * g1[i]) << i;
}

TEST(DataParallel, FourRanksBehindASlowNetworkTrainTheWeightsOfOneRankOf4B) {
  if (!kHaveGloo) GTEST_SKIP() << "built without the Gloo headers (libgloo-dev)";
  const fs::path dir = fresh_dir("dp_slow_network");
  testing::record_twist_episodes(dir / "episodes", 3);
  // Issue 28's simulated multi-node run: netem is not available in every kernel, so the delay is
  // injected at the process group (docs/distributed.md, "Simulating a slow network"). Few steps:
  // four ranks share the machine's cores. The recipe is the 2-rank equivalence test's.
  const auto base = recipe(dir / "episodes", {"policy.head=token", "steps=4", "optim.eps=1e-6",
                                              "log_every=1", "eval_every=0", "checkpoint_every=0",
                                              "data.val_batches=0", "data.augment.shift_px=1"});
  train(plus(base, {"--set", "batch_size=8", "--out", (dir / "one").string()}), dir / "one.log");
  const std::string four =
      train(plus(base, {"--set", "batch_size=2", "--nproc", "4", "--out", (dir / "four").string()}),
            dir / "four.log", {"VLA_DIST_DELAY_MS=20"});
  EXPECT_NE(four.find("batch_size 2 per rank × grad_accum 1 × 4 ranks"), std::string::npos) << four;
  EXPECT_NE(four.find("VLA_DIST_DELAY_MS=20: every collective completes no earlier"),
            std::string::npos)
      << four;
  EXPECT_NE(four.find("data parallel: communication share 0."), std::string::npos) << four;
  // One collective per step: the gradients fit one bucket and the loss rides in it (a separate
  // loss all-reduce would pay the 20 ms a second time).
  EXPECT_NE(four.find("blocked in 1.0 collective(s) per step"), std::string::npos) << four;
  // The same tolerance as two ranks: the latency changes when the ranks wait, not what they sum.
  const char* model = "model.safetensors";
  EXPECT_LT(max_abs_diff(checkpoint_file(dir / "one", "step_000004", model),
                         checkpoint_file(dir / "four", "step_000004", model)),
            1e-5);
  const auto l1 = losses(dir / "one"), l4 = losses(dir / "four");
  ASSERT_EQ(l1.size(), l4.size());
  for (std::size_t i = 0; i < l1.size(); ++i) EXPECT_NEAR(l1[i].second, l4[i].second, 1e-4) << i;
  // Rank 0's share of each step spent blocked in collectives: reported on every line, in (0, 1]
  // (how large depends on the machine's speed, which a test must not assume).
  const auto shares = comm_shares(dir / "four");
  ASSERT_EQ(shares.size(), 4u);
  for (double c : shares) {
    EXPECT_GT(c, 0.0);
    EXPECT_LE(c, 1.0);
  }
  for (double c : comm_shares(dir / "one")) EXPECT_TRUE(std::isnan(c)) << "one process: no share";
}

TEST(DataParallel, TwoRanksKilledAndResumedEndLikeAnUninterruptedRun) {
  if (!kHaveGloo) GTEST_SKIP() << "built without the Gloo headers (libgloo-dev)";
  const fs::path dir = fresh_dir("dp_resume");
  testing::record_twist_episodes(dir / "episodes", 3);
  // The flow head draws noise on every rank: each rank's generator must come back.
  const auto base = plus(
      recipe(dir / "episodes", {"steps=60", "batch_size=2", "checkpoint_every=5",
                                "keep_checkpoints=20", "eval_every=10", "log_every=1",
                                "data.augment.shift_px=1", "ema.enabled=true", "ema.decay=0.9"}),
      {"--nproc", "2"});
  train(plus(base, {"--out", (dir / "straight").string()}), dir / "straight.log");

  const fs::path killed = dir / "killed";
  const Child c =
      spawn(plus({"train"}, plus(base, {"--out", killed.string()})), {}, dir / "killed.log");
  const auto end = Clock::now() + std::chrono::seconds(120);
  while (!fs::exists(killed / "checkpoints" / "latest") && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(c.pid, SIGKILL);  // the launcher; its ranks die with it (PR_SET_PDEATHSIG)
  wait_for(c.pid, std::chrono::seconds(10));
  const std::int64_t at = read_trainer_state(latest_checkpoint(killed)).state.step;
  ASSERT_LT(at, 60) << "the run ended before the kill; nothing was resumed";
  EXPECT_EQ(read_trainer_state(latest_checkpoint(killed)).state.world_size, 2);

  // One rank cannot resume a two-rank run (its global batch and noise streams are two ranks').
  std::vector<std::string> resume_one = base;
  resume_one.resize(resume_one.size() - 2);  // drop --nproc 2
  const Child one = spawn(plus({"train"}, plus(resume_one, {"--out", killed.string(), "--resume"})),
                          {}, dir / "one.log");
  const auto one_status = wait_for(one.pid, std::chrono::seconds(60));
  ASSERT_TRUE(one_status.has_value());
  EXPECT_NE(WEXITSTATUS(*one_status), 0);
  EXPECT_NE(read_text(dir / "one.log").find("resume it with WORLD_SIZE=2"), std::string::npos)
      << read_text(dir / "one.log");

  train(plus(base, {"--out", killed.string(), "--resume"}), dir / "resumed.log");
  for (const char* step : {"step_000055", "step_000060"}) {
    SCOPED_TRACE(step);
    for (const char* file : {"model.safetensors", "trainer_state.safetensors"}) {
      EXPECT_EQ(max_abs_diff(checkpoint_file(dir / "straight", step, file),
                             checkpoint_file(killed, step, file)),
                0.0)
          << file;
    }
  }
  const auto rng = tensors_of(checkpoint_file(killed, "step_000060", "trainer_state.safetensors"));
  EXPECT_TRUE(rng.count("rng/torch") && rng.count("rng/torch/rank1"));
  EXPECT_EQ(losses(dir / "straight"), losses(killed));
}

int free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

// Waits until rank 0 has logged a training step (the ranks are inside their collectives).
void wait_for_training(const fs::path& run) {
  const auto end = Clock::now() + std::chrono::seconds(120);
  while (Clock::now() < end) {
    if (read_text(run / "metrics.jsonl").find("\"loss\"") != std::string::npos) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ADD_FAILURE() << "rank 0 never logged a step";
}

TEST(DataParallel, ARankKilledMidRunFailsTheOthersWithinTheTimeout) {
  if (!kHaveGloo) GTEST_SKIP() << "built without the Gloo headers (libgloo-dev)";
  const fs::path dir = fresh_dir("dp_kill");
  testing::record_twist_episodes(dir / "episodes", 3);
  const auto args =
      plus(plus({"train"}, recipe(dir / "episodes", {"steps=1000000", "batch_size=2", "log_every=1",
                                                     "checkpoint_every=0", "eval_every=0"})),
           {"--dist-timeout", "20", "--out", (dir / "run").string()});
  // Ranks started by hand, as torchrun or a multi-host script would start them.
  const std::string port = "MASTER_PORT=" + std::to_string(free_port());
  const Child r0 =
      spawn(args, {"RANK=0", "WORLD_SIZE=2", "MASTER_ADDR=127.0.0.1", port}, dir / "rank0.log");
  const Child r1 =
      spawn(args, {"RANK=1", "WORLD_SIZE=2", "MASTER_ADDR=127.0.0.1", port}, dir / "rank1.log");
  wait_for_training(dir / "run");
  kill(r1.pid, SIGKILL);
  wait_for(r1.pid, std::chrono::seconds(10));
  const auto t0 = Clock::now();
  // Stated bound: the survivor exits within the 20 s collective timeout plus 10 s of slack.
  const auto status = wait_for(r0.pid, std::chrono::seconds(30));
  const std::string out = read_text(dir / "rank0.log");
  ASSERT_TRUE(status.has_value()) << "rank 0 still running 30 s after rank 1 died:\n" << out;
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) != 0) << out;
  EXPECT_NE(out.find("failed on rank 0 of 2"), std::string::npos) << out;
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 30.0);
}

std::vector<pid_t> children_of(pid_t pid) {
  std::vector<pid_t> out;
  std::ifstream in("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  for (pid_t c; in >> c;) out.push_back(c);
  return out;
}

// `vla train --nproc 2` on a run that never ends by itself, once both ranks are training.
Child start_endless_launcher(const fs::path& dir) {
  testing::record_twist_episodes(dir / "episodes", 3);
  const auto args =
      plus(plus({"train"}, recipe(dir / "episodes", {"steps=1000000", "batch_size=2", "log_every=1",
                                                     "checkpoint_every=0", "eval_every=0"})),
           {"--nproc", "2", "--out", (dir / "run").string()});
  const Child launcher = spawn(args, {}, dir / "launcher.log");
  wait_for_training(dir / "run");
  return launcher;
}

TEST(DataParallel, LauncherStopsTheRanksAndNamesTheOneThatDied) {
  if (!kHaveGloo) GTEST_SKIP() << "built without the Gloo headers (libgloo-dev)";
  const fs::path dir = fresh_dir("dp_launcher_kill");
  const Child launcher = start_endless_launcher(dir);
  const std::vector<pid_t> ranks = children_of(launcher.pid);
  ASSERT_EQ(ranks.size(), 2u);
  kill(ranks[1], SIGKILL);  // forked second: rank 1
  const auto status = wait_for(launcher.pid, std::chrono::seconds(30));
  const std::string out = read_text(dir / "launcher.log");
  ASSERT_TRUE(status.has_value()) << "the launcher still runs 30 s after rank 1 died:\n" << out;
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) != 0) << out;
  EXPECT_NE(out.find("rank 1 of 2 was killed by signal 9"), std::string::npos) << out;
  EXPECT_TRUE(children_of(launcher.pid).empty());
  EXPECT_NE(kill(ranks[0], 0), 0) << "rank 0 outlived the launcher";
}

TEST(DataParallel, LauncherPassesSigintOnToEveryRank) {
  if (!kHaveGloo) GTEST_SKIP() << "built without the Gloo headers (libgloo-dev)";
  const fs::path dir = fresh_dir("dp_launcher_sigint");
  const Child launcher = start_endless_launcher(dir);
  const std::vector<pid_t> ranks = children_of(launcher.pid);
  ASSERT_EQ(ranks.size(), 2u);
  kill(launcher.pid, SIGINT);  // Ctrl-C
  const auto status = wait_for(launcher.pid, std::chrono::seconds(30));
  const std::string out = read_text(dir / "launcher.log");
  ASSERT_TRUE(status.has_value()) << out;
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) != 0) << out;
  EXPECT_NE(out.find("interrupted (Interrupt, passed on to every rank)"), std::string::npos) << out;
  for (pid_t r : ranks) EXPECT_NE(kill(r, 0), 0) << "rank pid " << r << " outlived the launcher";
}

TEST(DataParallel, BadLaunchVariablesAreErrorsNamingTheVariable) {
  const fs::path dir = fresh_dir("dp_env");
  const std::vector<std::string> args = {"train", "--config",
                                         testing::data_file("tiny_flow.yaml").string(), "--out",
                                         (dir / "run").string()};
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"WORLD_SIZE=two"}, "WORLD_SIZE='two'"},
      {{"WORLD_SIZE=2", "RANK=2", "MASTER_ADDR=127.0.0.1", "MASTER_PORT=29500"}, "RANK=2"},
      {{"WORLD_SIZE=2", "RANK=-1"}, "RANK='-1'"},
      {{"WORLD_SIZE=2", "RANK=1", "MASTER_PORT=29500"}, "MASTER_ADDR is not set"},
      {{"WORLD_SIZE=2", "RANK=1", "MASTER_ADDR=127.0.0.1"}, "MASTER_PORT is not set"},
      {{"WORLD_SIZE=2", "RANK=1", "MASTER_ADDR=127.0.0.1", "MASTER_PORT=70000"},
       "MASTER_PORT='70000'"},
      {{"WORLD_SIZE=2", "RANK=0", "LOCAL_RANK=x", "MASTER_ADDR=h", "MASTER_PORT=1"},
       "LOCAL_RANK='x'"},
  };
  for (const auto& [env, expected] : cases) {
    SCOPED_TRACE(expected);
    const Child c = spawn(args, env, dir / "out.log");
    const auto status = wait_for(c.pid, std::chrono::seconds(60));
    ASSERT_TRUE(status.has_value());
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 1);
    const std::string out = read_text(dir / "out.log");
    EXPECT_NE(out.find(expected), std::string::npos) << out;
    EXPECT_NE(out.find("environment variable"), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(dir / "run")) << "nothing is written before the launch is valid";
  }
  // The simulated latency (docs/distributed.md) is refused unless a finite number of ms >= 0.
  for (const char* bad : {"-1", "nan", "inf", "5ms", ""}) {
    if (!kHaveGloo) break;
    SCOPED_TRACE(bad);
    const Child c = spawn(
        args,
        {"WORLD_SIZE=2", "RANK=0", "MASTER_ADDR=127.0.0.1",
         "MASTER_PORT=" + std::to_string(free_port()), std::string("VLA_DIST_DELAY_MS=") + bad},
        dir / "delay.log");
    const auto status = wait_for(c.pid, std::chrono::seconds(60));
    ASSERT_TRUE(status.has_value());
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 1);
    const std::string out = read_text(dir / "delay.log");
    EXPECT_NE(out.find("environment variable VLA_DIST_DELAY_MS='" + std::string(bad) +
                       "': expected a finite number of milliseconds >= 0"),
              std::string::npos)
        << out;
    EXPECT_FALSE(fs::exists(dir / "run"));
  }
  // --nproc inside another launcher's rank is refused.
  const Child c = spawn(plus(args, {"--nproc", "2"}), {"WORLD_SIZE=2"}, dir / "nested.log");
  ASSERT_TRUE(wait_for(c.pid, std::chrono::seconds(60)).has_value());
  EXPECT_NE(read_text(dir / "nested.log").find("--nproc: WORLD_SIZE is already set"),
            std::string::npos)
      << read_text(dir / "nested.log");
}

}  // namespace
}  // namespace vla::train
