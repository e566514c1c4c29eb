// POST /v1/act throughput and latency through the whole server (HTTP parsing, base64 + PNG
// decoding, policy inference on the worker pool, JSON reply) with 1, 4 and 16 concurrent
// loopback clients on keep-alive connections: requests/s and p50/p99 latency per setting.
//
//   build/bench/serve_bench --benchmark_counters_tabular=true
//   VLA_BENCH_CHECKPOINT=models/nav_demo build/bench/serve_bench    (a trained checkpoint)
//
// Default policy: the "flow" preset (docs/models.md) with nav's [16, 2] twist chunks, untrained
// (speed does not depend on the weights), saved and loaded back like `vla serve` does. The server
// runs without a robot session (policy-server mode), 2 worker threads (this machine's cores).
// Links: vla_serve vla_text benchmark::benchmark (+ the torch PCH for Policy::create).
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <algorithm>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <vector>

#include "vla/core/image.h"
#include "vla/core/json_command.h"
#include "vla/policy/policy.h"
#include "vla/runtime/policy_source.h"
#include "vla/serve/base64.h"
#include "vla/serve/server.h"
#include "vla/text/bpe_trainer.h"

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

std::filesystem::path bench_checkpoint() {
  if (const char* dir = std::getenv("VLA_BENCH_CHECKPOINT")) return dir;
  const auto dir = std::filesystem::temp_directory_path() / "vla_serve_bench_policy";
  if (std::filesystem::exists(dir / "config.json")) return dir;
  std::vector<std::string> corpus;
  for (int i = 0; i < 40; ++i) {
    corpus.push_back("go to the red ball");
    corpus.push_back("find the medical kit and move to it");
    corpus.push_back(
        vla::JsonCommand{vla::JsonCommand::Kind::kMove, 0.25 * i, 0, false}.to_json_text());
  }
  vla::text::BpeTrainerConfig tokenizer;
  tokenizer.vocab_size = 300;
  tokenizer.special_tokens = {"<|endoftext|>"};
  vla::policy::PolicyConfig config = vla::policy::PolicyConfig::preset("flow");
  config.action_dim = 2;
  auto policy = vla::policy::Policy::create(
      config, vla::text::train_bpe_tokenizer_json(corpus, tokenizer), 0);
  policy->model()->eval();
  std::filesystem::create_directories(dir);
  policy->save(dir);
  return dir;
}

struct Fixture {
  std::unique_ptr<vla::serve::Server> server;
  std::string body;
  Fixture() {
    torch::set_num_threads(1);  // two workers on two cores
    auto source = vla::runtime::load_policy_source(bench_checkpoint());
    vla::serve::ServerConfig config;
    config.port = 0;
    config.worker_threads = 2;
    config.max_queued_jobs = 64;
    server = std::make_unique<vla::serve::Server>(config, source, nullptr);
    server->start();
    vla::Image image(128, 128, 3);
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 128; ++x) image.at(x, y, 0) = static_cast<std::uint8_t>(x + y);
    nlohmann::json j;
    for (const auto& camera : source->info().cameras) {
      j["images"][camera] = vla::serve::base64_encode(vla::encode_png(image));
    }
    j["instruction"] = "find the medical kit";
    // Policies with proprioception (nav_demo: x, y, yaw, v, omega) need a state of that length,
    // or every request is a 400 and the bench measures only the error path.
    const int state_dim = source->info().state_dim;
    if (state_dim > 0) j["state"] = std::vector<double>(static_cast<std::size_t>(state_dim), 0.0);
    body = j.dump();
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

std::mutex latencies_mutex;
std::vector<double> latencies_s;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

void BM_Act(benchmark::State& state) {
  Fixture& f = fixture();
  if (state.thread_index() == 0) {
    std::lock_guard lock(latencies_mutex);
    latencies_s.clear();
  }
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"),
                               static_cast<unsigned short>(f.server->port())));
  http::request<http::string_body> req(http::verb::post, "/v1/act", 11);
  req.set(http::field::host, "127.0.0.1");
  req.set(http::field::content_type, "application/json");
  req.keep_alive(true);
  req.body() = f.body;
  req.prepare_payload();
  beast::flat_buffer buffer;
  std::int64_t failures = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    http::write(stream, req);
    http::response<http::string_body> res;
    http::read(stream, buffer, res);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (res.result_int() != 200) ++failures;
    // Recorded inside the loop: its end is a barrier, the code after it is not.
    std::lock_guard lock(latencies_mutex);
    latencies_s.push_back(seconds);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["failures"] = benchmark::Counter(static_cast<double>(failures));
  state.counters["req_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  // Every thread has left the loop (a barrier), so thread 0 sees all latencies.
  if (state.thread_index() == 0) {
    std::lock_guard lock(latencies_mutex);
    state.counters["p50_ms"] = percentile(latencies_s, 0.50) * 1e3;
    state.counters["p99_ms"] = percentile(latencies_s, 0.99) * 1e3;
  }
}
BENCHMARK(BM_Act)->Threads(1)->Threads(4)->Threads(16)->UseRealTime()->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
