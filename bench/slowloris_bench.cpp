// The slowloris scenario of docs/serve.md, full length: a real Server over a real Session (the
// serve tests' tiny policy and SimRobot, default ServerConfig: 64 connections, 5 s request-head
// deadline) while 200 loopback connections send request heads one header line at a time and
// never finish them, reopening each one the server closes at once. A well-behaved client
// meanwhile sends GET /healthz and POST /v1/act in turn, each on a fresh connection. Prints the
// client's success rate and latency, the control loop's rate and jitter from the session's own
// loop stats, and what the server shed — first for a baseline without the attack.
//
//   build/bench/slowloris_bench [attack_seconds=60] [connections=200] [line_interval_s=1]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "../tests/serve/serve_fixture.h"
#include "../tests/serve/slow_attack.h"
#include "../tests/serve/test_client.h"

namespace {

using namespace vla::serve::testing;

struct LoopWindow {
  std::int64_t ticks = 0, overruns = 0;
  std::chrono::steady_clock::time_point at;
};

LoopWindow loop_now(vla::runtime::Session& s) {
  const auto c = s.status().executor.control;
  return {c.ticks, c.overruns, std::chrono::steady_clock::now()};
}

void report(const char* what, const ProbeResult& p, const LoopWindow& a, const LoopWindow& b,
            vla::runtime::Session& s) {
  const double seconds = std::chrono::duration<double>(b.at - a.at).count();
  const auto c = s.status().executor.control;
  std::printf("%s: %d requests, %d ok (%.2f%%), latency p50 %.1f / p99 %.1f / max %.1f ms\n", what,
              p.requests, p.ok, 100.0 * p.success_rate(), p.percentile_s(0.5) * 1e3,
              p.percentile_s(0.99) * 1e3, p.percentile_s(1.0) * 1e3);
  for (const auto& [failure, n] : p.failed) std::printf("  failed: %s x%d\n", failure.c_str(), n);
  std::printf(
      "  control loop: %.2f Hz over %.1f s (%lld ticks, %lld overruns); window jitter "
      "p99 %.2f / max %.1f ms\n",
      static_cast<double>(b.ticks - a.ticks) / seconds, seconds,
      static_cast<long long>(b.ticks - a.ticks), static_cast<long long>(b.overruns - a.overruns),
      c.jitter_s.p99 * 1e3, c.jitter_s.max * 1e3);
}

}  // namespace

int main(int argc, char** argv) {
  const double attack_s = argc > 1 ? std::atof(argv[1]) : 60.0;
  const int connections = argc > 2 ? std::atoi(argv[2]) : 200;
  const double interval_s = argc > 3 ? std::atof(argv[3]) : 1.0;
  auto f = start_server();
  const std::string body = nlohmann::json{
      {"images", {{"front", png_base64(32, 32, 0)}}},
      {"instruction", "find the medical kit"},
      {"seed", 1}}.dump();
  vla::runtime::Session& session = *f->session;
  session.set_instruction("go to the ball");
  std::this_thread::sleep_for(std::chrono::seconds(1));

  LoopWindow a = loop_now(session);
  const ProbeResult baseline = run_probe(f->port, std::chrono::seconds(5), body);
  report("baseline (no attack, 5 s)", baseline, a, loop_now(session), session);

  // A fresh episode: the 60 s budget (3000 steps) covers the whole attack, inference included.
  session.new_episode(4);
  session.set_instruction("go to the ball");
  SlowHeaderAttack attack(f->port, connections, interval_s);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  a = loop_now(session);
  const ProbeResult under =
      run_probe(f->port,
                std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                    std::chrono::duration<double>(attack_s)),
                body);
  const LoopWindow b = loop_now(session);
  const SlowAttackStats st = attack.stop();
  char title[128];
  std::snprintf(title, sizeof title, "under attack (%d slow connections, %.0f s)", connections,
                attack_s);
  report(title, under, a, b, session);
  std::printf(
      "  attack: %lld connections opened, %lld closed by the server (%lld with 503), "
      "%lld header lines, at most %d open\n",
      static_cast<long long>(st.connects), static_cast<long long>(st.closed_by_server),
      static_cast<long long>(st.refused_503), static_cast<long long>(st.lines_sent), st.open_max);
  std::istringstream metrics(f->server->metrics().render());
  for (std::string line; std::getline(metrics, line);) {
    if (line.starts_with("vla_http_shed_total") || line.starts_with("vla_http_rejected_total")) {
      std::printf("  server: %s\n", line.c_str());
    }
  }
  const bool pass = under.success_rate() >= 0.95 && under.percentile_s(0.99) < 0.2;
  std::printf("target (>= 95%% ok, p99 < 200 ms): %s\n", pass ? "met" : "NOT met");
  return 0;
}
