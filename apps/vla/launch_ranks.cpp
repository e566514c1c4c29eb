#include "launch_ranks.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <optional>

#include "vla/core/error.h"

extern char** environ;

namespace vla::app {
namespace {

using Clock = std::chrono::steady_clock;

// The environment of rank `r`: ours, less any rendezvous variables, plus the rank's.
std::vector<std::string> rank_environment(int r, int nproc, int port) {
  static const char* const kOurs[] = {
      "RANK=", "WORLD_SIZE=", "LOCAL_RANK=", "LOCAL_WORLD_SIZE=", "MASTER_ADDR=", "MASTER_PORT="};
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    bool ours = false;
    for (const char* k : kOurs) ours = ours || std::strncmp(*e, k, std::strlen(k)) == 0;
    if (!ours) env.emplace_back(*e);
  }
  env.push_back("RANK=" + std::to_string(r));
  env.push_back("LOCAL_RANK=" + std::to_string(r));
  env.push_back("WORLD_SIZE=" + std::to_string(nproc));
  env.push_back("LOCAL_WORLD_SIZE=" + std::to_string(nproc));
  env.push_back("MASTER_ADDR=127.0.0.1");
  env.push_back("MASTER_PORT=" + std::to_string(port));
  return env;
}

std::vector<char*> c_strings(std::vector<std::string>& v) {
  std::vector<char*> out;
  for (auto& s : v) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "was killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
  }
  return "stopped with wait status " + std::to_string(status);
}

}  // namespace

int pick_free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw_io(std::string("--nproc: socket(): ") + std::strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    const std::string why = std::strerror(errno);
    close(fd);
    throw_io("--nproc: could not find a free port on 127.0.0.1: " + why);
  }
  close(fd);
  return ntohs(addr.sin_port);
}

void launch_ranks(int nproc, const std::vector<std::string>& args) {
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
  const int port = pick_free_port();
  // Blocked before the forks so that no signal is lost between a fork and the wait below; each
  // child restores the old mask before exec.
  sigset_t watched, old;
  sigemptyset(&watched);
  for (int s : {SIGINT, SIGTERM, SIGCHLD}) sigaddset(&watched, s);
  sigprocmask(SIG_BLOCK, &watched, &old);
  std::vector<pid_t> pids;
  for (int r = 0; r < nproc; ++r) {
    // argv and envp are built before fork: after it only async-signal-safe calls are allowed.
    std::vector<std::string> argv_s{exe};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<std::string> env_s = rank_environment(r, nproc, port);
    std::vector<char*> argv = c_strings(argv_s), envp = c_strings(env_s);
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(1);  // the launcher died before the prctl
      sigprocmask(SIG_SETMASK, &old, nullptr);
      execve(exe.c_str(), argv.data(), envp.data());
      _exit(127);
    }
    if (pid < 0) {
      for (pid_t p : pids) kill(p, SIGKILL);
      sigprocmask(SIG_SETMASK, &old, nullptr);
      throw_io(std::string("--nproc: fork(): ") + std::strerror(errno));
    }
    pids.push_back(pid);
  }
  std::vector<bool> alive(pids.size(), true);
  std::size_t running = pids.size();
  std::optional<std::string> failure;
  std::optional<Clock::time_point> kill_at;
  int forwarded = 0;  // the SIGINT / SIGTERM the launcher passed on, if any
  auto signal_alive = [&](int sig) {
    for (std::size_t r = 0; r < pids.size(); ++r) {
      if (alive[r]) kill(pids[r], sig);
    }
  };
  while (running > 0) {
    timespec tick{0, 200'000'000};
    siginfo_t info;
    const int sig = sigtimedwait(&watched, &info, &tick);
    if (sig == SIGINT || sig == SIGTERM) {
      forwarded = sig;
      signal_alive(sig);
    }
    int status = 0;
    for (pid_t pid; (pid = waitpid(-1, &status, WNOHANG)) > 0;) {
      for (std::size_t r = 0; r < pids.size(); ++r) {
        if (pids[r] != pid || !alive[r]) continue;
        alive[r] = false;
        --running;
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (!ok && !failure) {
          failure = "rank " + std::to_string(r) + " of " + std::to_string(nproc) + " " +
                    describe_status(status);
          signal_alive(SIGTERM);
          kill_at = Clock::now() + std::chrono::seconds(10);
        }
      }
    }
    if (kill_at && Clock::now() > *kill_at) signal_alive(SIGKILL);
  }
  sigprocmask(SIG_SETMASK, &old, nullptr);
  if (forwarded != 0) {
    throw_io(std::string("vla train --nproc: interrupted (") + strsignal(forwarded) +
             ", passed on to every rank)");
  }
  if (failure) throw_io("vla train --nproc: " + *failure + "; the other ranks were stopped");
}

}  // namespace vla::app
