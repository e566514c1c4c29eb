// perf_suite: the policy half of `vla bench` (bench/harness/suite.h) as a small executable that
// needs only the policy modules (no simulator, no app): prints and writes the same JSON keys.
//
//   build/bench/perf_suite [--quick] [--threads N] [--iters N] [--no-python] [--json FILE]
#include <torch/torch.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <string>

#include "harness/fixtures.h"
#include "harness/suite.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"

int main(int argc, char** argv) {
  vla::bench::SuiteOptions o;
  std::string json_path;
  int iters = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "perf_suite: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--quick") {
      o.quick = true;
    } else if (a == "--no-python") {
      o.python = false;
    } else if (a == "--threads") {
      o.threads = std::stoi(next());
    } else if (a == "--iters") {
      iters = std::stoi(next());
    } else if (a == "--json") {
      json_path = next();
    } else {
      std::cerr
          << "usage: perf_suite [--quick] [--threads N] [--iters N] [--no-python] [--json F]\n";
      return 2;
    }
  }
  o.iters = iters > 0 ? iters : (o.quick ? 5 : 50);
  try {
    torch::set_num_threads(o.threads);
    const std::string src = vla::bench::source_dir();
    std::map<std::string, vla::bench::SuitePolicy> policies;
    for (const char* head :
         {"flow", "diffusion", "token", "json", "tabletop_flow", "bell_audio", "bell_deaf"}) {
      policies.emplace(head, vla::bench::load_suite_policy(head, o.quick, src + "/configs",
                                                           src + "/models/nav_demo"));
    }
    nlohmann::json j = {{"quick", o.quick}, {"threads", o.threads}};
    vla::bench::run_policy_suite(policies, o, j);
    std::cout << j.dump(2) << "\n";
    if (!json_path.empty()) vla::write_file_atomic(json_path, j.dump(2) + "\n");
    return j["parity_ok"].get<bool>() ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "perf_suite: " << e.what() << "\n";
    return 1;
  }
}
