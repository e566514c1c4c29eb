// `vla bench --family qwen2vl`: one JSON command at qwen2vl_2b_instruct() (one 224 x 224 image,
// a ~40-token text prompt around it, 40 tokens decoded greedily with the KV cache) split into
// vision / prefill / decode, and the seed's k = 10 vote decoded as one batch of ten sharing the
// prefill's cache (each weight read serves ten rows) against ten sequential commands.
#include <torch/torch.h>

#include <filesystem>

#include "harness/family_bench.h"
#include "harness/family_flops.h"
#include "harness/stats.h"
#include "vla/policy/families/qwen2vl/qwen2vl_checkpoint.h"
#include "vla/policy/families/qwen2vl/qwen2vl_image.h"
#include "vla/policy/families/qwen2vl/qwen2vl_kernels.h"
#include "vla/policy/families/qwen2vl/qwen2vl_vision.h"

namespace vla::bench {

// Named, not anonymous: the harness is compiled in unity groups, and the two family files' using
// directives would meet in one anonymous namespace.
namespace qwen2vl_family {

using nlohmann::json;
using namespace policy::qwen2vl;

constexpr std::int64_t kQwenBenchNewTokens = 40, kQwenBenchText = 20, kQwenBenchVote = 10;

struct QwenBenchCase {
  ImageBatch images;
  torch::Tensor ids;  // [1, T]
  std::int64_t grid_h = 0, grid_w = 0;
};

// System / user text (random ids) + <|vision_start|> + the image's tokens + <|vision_end|> +
// the instruction: ~106 prompt tokens for a 224 x 224 image (16 x 16 patches -> 64 tokens).
QwenBenchCase qwen_bench_case(const Config& c) {
  auto gen = at::detail::createCPUGenerator(20261);
  QwenBenchCase k;
  const torch::Tensor image = torch::randint(0, 256, {224, 224, 3}, gen).to(torch::kByte);
  const ImagePatches p = preprocess_image(image, c.vision_config);
  k.images.pixel_values = p.pixel_values;
  k.images.grids = {p.grid};
  k.grid_h = p.grid[1];
  k.grid_w = p.grid[2];
  const std::int64_t image_tokens = merged_token_count(p.grid, c.vision_config.spatial_merge_size);
  std::vector<std::int64_t> ids;
  auto text = [&](std::int64_t n) {
    const torch::Tensor t = torch::randint(0, 150000, {n}, gen);
    for (std::int64_t i = 0; i < n; ++i) ids.push_back(t[i].item<std::int64_t>());
  };
  text(kQwenBenchText);
  ids.push_back(c.vision_start_token_id);
  for (std::int64_t i = 0; i < image_tokens; ++i) ids.push_back(c.image_token_id);
  ids.push_back(c.vision_end_token_id);
  text(kQwenBenchText);
  k.ids = torch::tensor(ids, torch::kLong).unsqueeze(0);
  return k;
}

std::filesystem::path qwen_bench_dir(const FamilyBenchOptions& o) {
  const std::filesystem::path dir = o.dir.empty() ? "/tmp/vla_family_qwen2vl" : o.dir;
  if (!family_checkpoint_reusable(dir, to_json(qwen2vl_2b_instruct()),
                                  [&] { return to_json(load_config(dir / "config.json")); })) {
    std::fprintf(stderr, "writing a synthetic qwen2vl_2b_instruct() checkpoint to %s\n",
                 dir.c_str());
    write_synthetic_checkpoint(dir, qwen2vl_2b_instruct());
  }
  return dir;
}

// Greedy decoding of `steps` tokens after the prefill, `batch` rows sharing its cache.
torch::Tensor qwen_bench_decode(Qwen2VLForConditionalGenerationImpl& m, DecodeState state,
                                torch::Tensor last, std::int64_t batch, std::int64_t steps) {
  if (batch > 1) {
    state.cache = state.cache.expand(batch);
    state.rope_deltas = state.rope_deltas.expand({batch});
    last = last.expand({batch, -1});
  }
  torch::Tensor next = last.argmax(-1, /*keepdim=*/true);  // [B, 1]
  std::vector<torch::Tensor> out = {next};
  for (std::int64_t s = 1; s < steps; ++s) {
    const torch::Tensor logits = m.forward(next, nullptr, &state);
    next = logits.select(1, 0).argmax(-1, /*keepdim=*/true);
    out.push_back(next);
  }
  return torch::cat(out, 1);
}

struct QwenBenchTimes {
  double vision = 0, prefill = 0, decode = 0, command = 0, vote_batch = 0;
  double prefill_all_rows = 0;   // the same prefill with the LM head on every prompt row
  torch::Tensor prefill_logits;  // the prompt's logits [1, T, vocab] (accuracy vs fp32)
  torch::Tensor last_logits;     // the final position's [1, 1, vocab], from the timed prefill
};

QwenBenchTimes qwen_bench_time(Qwen2VLForConditionalGenerationImpl& m, const QwenBenchCase& k,
                               int iters) {
  torch::NoGradGuard no_grad;
  QwenBenchTimes t;
  t.vision = time_calls([&] { m.visual->forward(k.images.pixel_values, k.images.grids); }, iters, 1)
                 .p50_ms;
  DecodeState state;
  t.prefill = time_calls(
                  [&] {
                    state = DecodeState();
                    t.last_logits = m.forward(k.ids, &k.images, &state, /*last_only=*/true);
                  },
                  iters, 1)
                  .p50_ms;
  // The timed prefill is the policy's (the LM head on the last position, as the FLOP count
  // has it); the accuracy check reads every position's logits, from a pass timed beside it.
  t.prefill_all_rows =
      time_calls([&] { t.prefill_logits = m.forward(k.ids, &k.images); }, iters, 1).p50_ms;
  const torch::Tensor last = t.last_logits.select(1, 0);
  t.decode =
      time_calls([&] { qwen_bench_decode(m, state, last, 1, kQwenBenchNewTokens); }, iters, 1)
          .p50_ms;
  t.vote_batch =
      time_calls([&] { qwen_bench_decode(m, state, last, kQwenBenchVote, kQwenBenchNewTokens); },
                 iters, 1)
          .p50_ms;
  t.command = t.prefill + t.decode;
  return t;
}

json qwen_bench_run(Qwen2VLForConditionalGenerationImpl& m, const QwenBenchCase& k,
                    const std::string& dtype, const FamilyFlops& f, const InstructionPeaks& peaks,
                    int iters, torch::Tensor* logits) {
  reset_peak_rss();
  Stopwatch pack;
  const policy::families::KernelReport report =
      prepare_kernels(m, policy::families::resolve_family_kernels(dtype));
  json run;
  run["dtype"] = dtype;
  run["pack_s"] = pack.ms() / 1e3;
  run["packed_mb"] = static_cast<double>(report.packed_bytes) / (1 << 20);
  run["instruction"] =
      report.instruction.empty() ? "torch (per-product conversion)" : report.instruction;
  const QwenBenchTimes t = qwen_bench_time(m, k, iters);
  const double peak = family_peak_for(peaks, dtype);
  run["phases"] = {{"1 vision", family_phase(t.vision, f.vision, peak)},
                   {"2 prefill", family_phase(t.prefill - t.vision, f.prefill, peak)},
                   {"3 decode (39 tokens)", family_phase(t.decode, f.decode, peak)},
                   {"4 command", family_phase(t.command, f.total(), peak)}};
  run["command_p50_s"] = t.command / 1e3;
  run["extra"] = {
      {"decode ms/token", t.decode / (kQwenBenchNewTokens - 1)},
      {"prefill with the LM head on every prompt row / on the last (before / after)",
       t.prefill_all_rows / t.prefill},
      {"k=10 batch command s (prefill + batched decode)", (t.prefill + t.vote_batch) / 1e3},
      {"k=10 batch / one command", (t.prefill + t.vote_batch) / t.command},
      {"k=10 sequential s (10 x one command)", 10 * t.command / 1e3}};
  run["peak_rss_mb"] = peak_rss_mb();
  *logits = t.prefill_logits;
  prepare_kernels(m, policy::families::FamilyKernels::kOff);
  return run;
}

json run_bench(const FamilyBenchOptions& o, const InstructionPeaks& peaks) {
  const std::filesystem::path dir = qwen_bench_dir(o);
  auto model = load_model(dir);
  model->eval();
  const Config& c = model->config();
  const QwenBenchCase k = qwen_bench_case(c);
  // The timed prefill computes the LM head on the last prompt row only, as the policy does and
  // as the count has it.
  const FamilyFlops f =
      qwen2vl_command_flops(c, k.grid_h, k.grid_w, k.ids.size(1), kQwenBenchNewTokens);
  json out;
  out["config"] = "qwen2vl_2b_instruct";
  out["checkpoint"] = dir.string();
  out["prompt_tokens"] = k.ids.size(1);
  out["new_tokens"] = kQwenBenchNewTokens;
  out["flops"] = {{"vision_gflop", f.vision / 1e9},
                  {"prefill_gflop", f.prefill / 1e9},
                  {"decode_gflop", f.decode / 1e9},
                  {"total_gflop", f.total() / 1e9},
                  {"attention_gflop", f.attention / 1e9}};
  out["runs"] = run_family_dtypes(
      o.dtypes, "qwen2vl", "command_p50_s", [&](const std::string& dtype, torch::Tensor* logits) {
        return qwen_bench_run(*model, k, dtype, f, peaks, o.iters, logits);
      });
  if (o.python)
    out["python"] = {{"skipped",
                      "bench/reference/qwen2vl_reference.py has no KV-cache decoding (one full "
                      "forward per token) and prints every prompt logit as JSON (~16 M numbers "
                      "at 2B): not a timing reference at this size"}};
  return out;
}

}  // namespace qwen2vl_family

nlohmann::json bench_qwen2vl_family(const FamilyBenchOptions& o, const InstructionPeaks& peaks) {
  return qwen2vl_family::run_bench(o, peaks);
}

}  // namespace vla::bench
