// Load for the server's slow-client defences, shared by the serve tests and
// bench/slowloris_bench.cpp. Beast-free header.
//
//   SlowHeaderAttack — `connections` loopback connections that each send a request head one
//                      header line every `line_interval_s` and never finish it (slowloris);
//                      each one the server closes is reopened at once (the harshest variant:
//                      real tools reopen once per round). Runs on its own thread until stop().
//   run_probe        — a well-behaved client: GET /healthz and POST /v1/act in turn, each on a
//                      fresh connection (so every request must be admitted anew), for a while.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace vla::serve::testing {

struct SlowAttackStats {
  std::int64_t connects = 0;          // connections the attack opened
  std::int64_t closed_by_server = 0;  // ended by the server (shed, timed out or refused)
  std::int64_t refused_503 = 0;       // of those, answered 503 first
  std::int64_t lines_sent = 0;        // header lines written
  int open_max = 0;                   // most connections open at once
};

class SlowHeaderAttack {
 public:
  SlowHeaderAttack(int port, int connections, double line_interval_s);
  ~SlowHeaderAttack();  // stop()
  SlowHeaderAttack(const SlowHeaderAttack&) = delete;
  SlowHeaderAttack& operator=(const SlowHeaderAttack&) = delete;

  int open_now() const;
  SlowAttackStats stop();  // idempotent; closes every connection, joins the thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct ProbeResult {
  int requests = 0;
  int ok = 0;                         // status 200
  std::map<std::string, int> failed;  // "503", "exception: ..." → count
  std::vector<double> latencies_s;    // every request, failed ones included
  double success_rate() const { return requests ? static_cast<double>(ok) / requests : 0.0; }
  double percentile_s(double q) const;  // nearest rank, 0 when empty
};

// Until `duration` has passed; `pause` between requests.
ProbeResult run_probe(int port, std::chrono::steady_clock::duration duration,
                      const std::string& act_body,
                      std::chrono::steady_clock::duration pause = std::chrono::milliseconds(20));

}  // namespace vla::serve::testing
