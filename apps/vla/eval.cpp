// `vla eval`: evaluate a policy checkpoint — the seed-001 offline protocol on a frame dataset's
// test split and/or closed-loop episodes in any world (--world, sim/registry.h) — and write
// report.md, report.html, results.json and the plots into --out. A thin layer over vla::eval.
#include <torch/torch.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "eval_suite.h"
#include "eval_workers.h"
#include "family_options.h"
#include "vla/core/error.h"
#include "vla/core/progress.h"
#include "vla/eval/closed_loop.h"
#include "vla/eval/episode_claims.h"
#include "vla/eval/failure_classes.h"
#include "vla/eval/offline_eval.h"
#include "vla/eval/report.h"
#include "vla/eval/shard_merge.h"
#include "vla/eval/source_closed_loop.h"
#include "vla/eval/step_trace_csv.h"
#include "vla/policy/model_family.h"
#include "vla/policy/policy.h"
#include "vla/runtime/family_source.h"
#include "vla/sim/registry.h"

namespace vla::app {
namespace {

struct EvalOptions {
  std::string policy, expert, offline, qa, trace, out = "eval_out";
  int closed_loop = 0;
  int workers = 1;          // processes the closed loop runs in (eval_workers.h)
  int threads = 0;          // torch intra-op threads; 0 = libtorch's default
  bool shard_only = false;  // a rank of --workers: write its shard, the launcher merges
  bool held_out = false;
  std::uint64_t seed = 0;
  eval::OfflineConfig off;
  eval::ClosedLoopConfig cl;
  eval::QaEvalConfig qa_config;
  std::string suite;  // --suite: a benchmark suite instead of the modes above (eval_suite.h)
  eval::SuiteEvalConfig suite_config;
  std::vector<std::string> env_settings;  // --env-setting NAME=VALUE
  std::string tokenizer;                  // --tokenizer: a family checkpoint's tokenizer.json
  std::string kernels = "off";            // --kernels: a family checkpoint's products
  // A published-family checkpoint (SmolVLA, Qwen2-VL) as an ActionSource: closed loop only.
  std::shared_ptr<runtime::ActionSource> family;
};

// --suite runs alone: a checkpoint or `expert`, none of the other modes.
void check_suite_usage(const EvalOptions& o) {
  if (o.policy.empty() || !o.expert.empty()) {
    throw CLI::ValidationError(
        "vla eval", "--suite needs --policy CKPT (or --policy expert, or detector for bell)");
  }
  if (!o.offline.empty() || !o.qa.empty() || o.closed_loop > 0 || o.workers > 1) {
    throw CLI::ValidationError(
        "vla eval", "--suite runs on its own: drop --offline, --qa, --closed-loop and --workers");
  }
}

// The suite's settings from the flags it shares with the closed loop.
eval::SuiteEvalConfig suite_config(const EvalOptions& o) {
  eval::SuiteEvalConfig c = o.suite_config;
  c.world = o.cl.world;
  c.suite = o.suite;
  c.seed = o.seed;
  c.max_steps = o.cl.max_steps;
  c.replan_every = o.cl.replan_every;
  c.image_width = o.cl.image_width;
  c.image_height = o.cl.image_height;
  for (const std::string& kv : o.env_settings) {
    const auto eq = kv.find('=');
    if (eq != std::string::npos && kv.substr(0, eq) == "speech_bank") {
      c.speech_bank = kv.substr(eq + 1);  // a directory, the one setting that is not a number
      continue;
    }
    double value = 0.0;
    std::size_t used = 0;
    try {
      if (eq != std::string::npos) value = std::stod(kv.substr(eq + 1), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (eq == std::string::npos || eq == 0 || used == 0 || used != kv.size() - eq - 1) {
      throw CLI::ValidationError("vla eval", "--env-setting wants NAME=NUMBER, got '" + kv + "'");
    }
    c.env_settings[kv.substr(0, eq)] = value;
  }
  return c;
}

// Usage errors (exit 2) before anything is loaded.
void check_usage(EvalOptions& o) {
  if (o.offline.empty() && o.closed_loop == 0 && o.qa.empty()) {
    throw CLI::ValidationError("vla eval",
                               "give --offline FRAMES_DIR, --closed-loop N and/or --qa QA_DIR");
  }
  if (o.policy.empty() == o.expert.empty()) {
    throw CLI::ValidationError("vla eval", "give exactly one of --policy DIR and --expert KIND");
  }
  if (!o.expert.empty() && (!o.offline.empty() || !o.qa.empty() || o.closed_loop == 0)) {
    throw CLI::ValidationError("vla eval",
                               "--expert runs closed-loop episodes only (--closed-loop N)");
  }
  if (o.workers > 1 && (o.closed_loop == 0 || !o.trace.empty())) {
    throw CLI::ValidationError("vla eval", o.closed_loop == 0
                                               ? "--workers N runs closed-loop episodes "
                                                 "(--closed-loop N)"
                                               : "--trace writes one file from one process: "
                                                 "run it with --workers 1");
  }
  if (o.workers > 1 && std::getenv("WORLD_SIZE") != nullptr && !o.shard_only) {
    throw CLI::ValidationError("vla eval",
                               "--workers: WORLD_SIZE is already set (this process is a rank of "
                               "another launcher); drop --workers or unset WORLD_SIZE");
  }
  if (o.closed_loop > 0) {
    // An unknown target of the world is a usage error, named before anything is loaded.
    try {
      o.cl.validate();
    } catch (const Error& e) {
      throw CLI::ValidationError("vla eval", e.what());
    }
  }
}

// `vla eval --workers N` hands the episodes out through this file in OUT/shards/, named to
// its ranks by this variable; ranks of an outside launcher (no variable) keep round-robin shards.
constexpr const char* kClaimsFile = "claims";
constexpr const char* kClaimsVariable = "VLA_EVAL_CLAIMS";

// The closed-loop episodes of this process's shard (all of them unsharded) of a policy, or of
// the world's expert when `policy` is null, with a progress bar (rank 0 only when sharded).
// With `claims` (the --workers launcher's ranks) the episodes are handed out one at a time
// (eval/episode_claims.h) and rank 0's bar counts every rank's finished episodes.
eval::ClosedLoopResult run_closed_loop_shard(EvalOptions& o, const policy::Policy* policy,
                                             eval::EpisodeClaims* claims = nullptr) {
  const std::size_t targets =
      o.cl.targets.empty() ? o.cl.sim_world().targets().size() : o.cl.targets.size();
  const int plan = o.closed_loop * static_cast<int>(targets) * (o.held_out ? 2 : 1);
  const eval::EpisodeShard& shard = o.cl.shard;
  const int mine = claims ? plan : (plan - shard.index + shard.count - 1) / shard.count;
  if (claims) o.cl.claim = [claims](int index) { return claims->claims(index); };
  std::unique_ptr<ProgressBar> bar;
  if (shard.index == 0) {
    const std::string ranks = std::to_string(shard.count);
    bar = std::make_unique<ProgressBar>(claims            ? "episodes (" + ranks + " ranks)"
                                        : shard.count > 1 ? "episodes (rank 0 of " + ranks + ")"
                                                          : std::string("episodes"),
                                        mine);
  }
  int successes = 0;
  std::int64_t shown = 0;
  auto on_episode = [&](int done, int, const eval::EpisodeResult& e) {
    successes += e.success ? 1 : 0;
    const std::int64_t all = claims ? claims->finished() : shown + 1;
    if (!bar) return;
    bar->set_field("success%", 100.0 * successes / done);  // this rank's
    bar->advance(all - shown);
    shown = all;
  };
  std::unique_ptr<eval::StepTraceCsv> trace;
  eval::StepObserver on_step;
  if (!o.trace.empty()) {
    trace = std::make_unique<eval::StepTraceCsv>(o.trace);
    on_step = [&trace](const eval::StepTrace& t) { trace->write(t); };
  }
  eval::ClosedLoopResult r =
      o.family ? eval::run_closed_loop_source(*o.family, o.cl, on_episode, on_step)
      : policy ? eval::run_closed_loop(*policy, o.cl, on_episode, on_step)
               : eval::run_closed_loop_expert(o.expert, o.cl, on_episode, on_step);
  if (bar) bar->finish();
  return r;
}

// The summary lines of a whole closed-loop run.
void print_closed_loop_summary(const eval::ClosedLoopResult& r) {
  for (const auto& g : r.groups) {
    std::printf(
        "closed loop [%s paraphrases, %s layouts]: success %d/%d (%.1f%%, 95%% CI "
        "%.1f-%.1f%%), mean steps %.1f, collisions %d, wrong target %d\n",
        g.paraphrases.c_str(), g.layout.c_str(), g.successes, g.episodes, 100.0 * g.success_rate(),
        100.0 * g.success_ci.lo, 100.0 * g.success_ci.hi, g.mean_steps, g.collisions,
        g.wrong_target);
  }
  // Why episodes failed, from the episodes' end states (docs/experiments/nav.md, "Closed-loop
  // diagnosis").
  const eval::FailureCounts f = eval::classify_failures(r.episodes, r.config);
  std::printf(
      "failures: %d of %d (%d with collisions): timed out %d (%d with collisions), stopped "
      "far %d, stopped not facing %d, wrong target %d\n",
      f.failed, f.episodes, f.failed_with_collisions, f.timed_out, f.timed_out_collided,
      f.stopped_far, f.stopped_not_facing, f.wrong_target);
}

// The whole closed loop: in this process, in --workers local ranks, or as one rank of an
// outside launcher (RANK / WORLD_SIZE). Returns false when this process is a rank that only
// writes its shard (no report).
bool run_closed_loop_episodes(EvalOptions& o, const policy::Policy* policy, eval::EvalRun& run) {
  o.cl.episodes_per_target = o.closed_loop;
  o.cl.held_out = o.held_out;
  o.cl.seed = o.seed;
  const std::filesystem::path shards = shard_dir(o.out);
  if (o.workers > 1) {
    std::filesystem::remove_all(shards);
    std::filesystem::create_directories(shards);
    // The ranks take episodes one at a time from this file (they inherit the variable).
    eval::EpisodeClaims::create(shards / kClaimsFile);
    setenv(kClaimsVariable, (shards / kClaimsFile).c_str(), /*overwrite=*/1);
    const int cores = std::max(1u, std::thread::hardware_concurrency());
    launch_eval_workers(o.workers, o.threads > 0 ? o.threads : std::max(1, cores / o.workers));
  } else {
    o.cl.shard = shard_from_environment();
    if (o.cl.shard.count == 1) {
      run.closed_loop = run_closed_loop_shard(o, policy);
      print_closed_loop_summary(*run.closed_loop);
      return true;
    }
    std::filesystem::create_directories(shards);
    std::unique_ptr<eval::EpisodeClaims> claims;
    if (const char* file = std::getenv(kClaimsVariable); file && o.shard_only) {
      claims = std::make_unique<eval::EpisodeClaims>(file);
    }
    eval::write_shard(shards, o.cl.shard.index, run_closed_loop_shard(o, policy, claims.get()));
    if (o.shard_only || o.cl.shard.index != 0) return false;
    wait_for_shards(shards, o.cl.shard.count, 24 * 3600.0);
  }
  const int count = o.workers > 1 ? o.workers : o.cl.shard.count;
  std::vector<eval::ClosedLoopResult> parts;
  for (int k = 0; k < count; ++k) parts.push_back(eval::read_shard(shards, k));
  o.cl.shard = {};
  run.closed_loop = eval::merge_shards(o.cl, std::move(parts));
  std::filesystem::remove_all(shards);
  print_closed_loop_summary(*run.closed_loop);
  return true;
}

// A SmolVLA / Qwen2-VL checkpoint (docs/families.md): closed-loop episodes through its
// ActionSource; the offline and QA protocols read libvla heads and are refused up front.
void load_family_checkpoint(EvalOptions& o, eval::EvalRun& run) {
  if (!o.offline.empty() || !o.qa.empty()) {
    throw CLI::ValidationError("vla eval",
                               "--policy " + o.policy + " is a " +
                                   policy::family_name(policy::detect_family(o.policy)) +
                                   " checkpoint: only --closed-loop evaluates it");
  }
  runtime::FamilySourceOptions options;
  options.tokenizer = o.tokenizer;
  options.kernels = o.kernels;
  o.family = runtime::load_family_source(o.policy, options);
  eval::check_source_fits_world(o.family->info(), o.cl.sim_world());  // before any episode
  run.policy_dir = o.policy;
  run.head = o.family->info().head;
}

void run_eval(EvalOptions& o) {
  if (!o.suite.empty()) {
    check_suite_usage(o);
    if (o.threads > 0) torch::set_num_threads(o.threads);
    run_suite_eval(o.policy, suite_config(o), o.out);
    return;
  }
  check_usage(o);
  if (o.threads > 0) torch::set_num_threads(o.threads);
  // A rank of --workers runs closed-loop episodes only; the launcher did the rest.
  if (o.shard_only) o.offline.clear(), o.qa.clear();
  std::shared_ptr<const policy::Policy> policy;
  eval::EvalRun run;
  if (o.expert.empty() && runtime::is_family_checkpoint(o.policy)) {
    load_family_checkpoint(o, run);
  } else if (o.expert.empty()) {
    policy = policy::Policy::load(o.policy);
    run.policy_dir = o.policy;
    run.head = policy->config().head;
  } else {
    run.policy_dir = "expert:" + o.expert;
    run.head = "expert_" + o.expert;
  }
  run.seed = o.seed;
  if (!o.offline.empty()) {
    o.off.seed = o.seed;
    std::unique_ptr<ProgressBar> bar;  // made on the first frame, once the split size is known
    run.offline = eval::run_offline(*policy, o.offline, o.off, [&](int, int total) {
      if (!bar) bar = std::make_unique<ProgressBar>("offline", total);
      bar->advance();
    });
    if (bar) bar->finish();
    const auto& r = *run.offline;
    std::printf(
        "offline: %zu test frames, JSON validity %.1f%%, category accuracy %.1f%%, mean "
        "Riemannian distance %.3f\n",
        r.test_frames, 100.0 * r.json_validity(), 100.0 * r.overall.accuracy(), r.mean_riemannian);
  }
  if (!o.qa.empty()) {
    std::unique_ptr<ProgressBar> bar;
    run.qa = eval::run_qa_eval(*policy, o.qa, o.qa_config, [&](int, int total) {
      if (!bar) bar = std::make_unique<ProgressBar>("qa", total);
      bar->advance();
    });
    if (bar) bar->finish();
    std::printf("qa: %d rows, exact-match accuracy %.1f%%\n", run.qa->overall.n,
                100.0 * run.qa->overall.accuracy());
  }
  if (o.closed_loop > 0 && !run_closed_loop_episodes(o, policy.get(), run)) return;
  const auto files = eval::write_report(o.out, run);
  std::cout << "wrote " << files.size() << " files to " << o.out << " (report.html, "
            << "report.md, results.json)\n";
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Evaluate a policy: seed-001 offline metrics, closed-loop episodes and/or visual QA");
  cmd->add_option("--policy", o->policy,
                  "policy checkpoint directory (config.json, ...); with --suite, `expert` runs "
                  "the world's scripted expert");
  add_family_checkpoint_options(cmd, o->tokenizer, o->kernels);
  cmd->add_option("--world,--task", o->cl.world,
                  "closed loop and --suite: the world (default: the first listed)")
      ->check(CLI::IsMember(sim::world_names()));
  cmd->add_option("--expert", o->expert,
                  "closed loop only: drive with the world's scripted expert instead of a policy, "
                  "in the named action interface (nav: twist or json; tabletop: joint_position), "
                  "under the same plan and success rule")
      ->check(CLI::IsMember(
          {"twist", "json", "joint_position", "joint_delta", "ee_delta", "loco_command"}));
  cmd->add_option("--offline", o->offline,
                  "frame dataset directory (labels.csv + images/): run the seed-001 protocol on "
                  "its test split (JSON policies)");
  cmd->add_option("--closed-loop", o->closed_loop, "closed-loop episodes per target")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--held-out", o->held_out,
                "also run every closed-loop episode with a held-out paraphrase");
  cmd->add_option("--out", o->out, "report directory")->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of sampling and unseen layouts")->capture_default_str();
  cmd->add_option("--samples", o->off.samples, "offline: samples per frame (k)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--temperature", o->off.temperature,
                  "offline: sampling temperature (<= 0: the policy's, or 1.0 if it is greedy)");
  cmd->add_option("--max-frames", o->off.max_frames, "offline: evaluate at most this many frames")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--max-steps", o->cl.max_steps, "closed loop: step budget (0 = world default)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--replan-every", o->cl.replan_every,
                  "closed loop, twist policies: chunk actions executed before re-planning "
                  "(0 = the whole chunk)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--max-move", o->cl.max_move_m,
                  "closed loop, JSON policies: metres a move executes at most before the policy "
                  "is asked again (0 = the whole move)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--width", o->cl.image_width,
                  "closed loop: front camera width rendered (the policy resizes to its "
                  "image_size; match the recording's --width)")
      ->check(CLI::Range(8, 1024))
      ->capture_default_str();
  cmd->add_option("--height", o->cl.image_height, "closed loop: front camera height rendered")
      ->check(CLI::Range(8, 1024))
      ->capture_default_str();
  cmd->add_option("--layouts", o->cl.layouts, "closed loop: seen, unseen or both (alternating)")
      ->check(CLI::IsMember({"both", "seen", "unseen"}))
      ->capture_default_str();
  cmd->add_option("--train-seed", o->cl.train_seed,
                  "closed loop: seed the training episodes were recorded with (seen layouts)")
      ->capture_default_str();
  cmd->add_option("--qa", o->qa,
                  "QA set directory (qa.csv + images): exact-match accuracy of the backbone's "
                  "answers (stage-1 skill, before/after fine-tuning)");
  cmd->add_option("--max-qa", o->qa_config.max_rows, "QA: evaluate at most this many rows")
      ->check(CLI::Range(0, 100000000));
  cmd->add_option("--blend", o->cl.blend,
                  "closed loop, twist policies: none (the newest chunk's row) or ensemble (ACT "
                  "temporal ensembling over the chunks covering each step, as vla serve runs)")
      ->check(CLI::IsMember({"none", "ensemble"}))
      ->capture_default_str();
  cmd->add_option("--targets", o->cl.targets,
                  "closed loop: targets to run, comma-separated (default: every target of the "
                  "world; nav: ball, medkit, trash_bin)")
      ->delimiter(',');
  cmd->add_option("--trace", o->trace,
                  "closed loop: write one CSV row per control step (pose, goal view, the action "
                  "sent and the scripted expert's action in the same state)");
  cmd->add_option("--gif-episodes", o->cl.gif_episodes, "closed loop: episodes in the GIF")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_option("--workers", o->workers,
                  "closed loop: run the episodes in this many processes and merge one report "
                  "(identical to --workers 1's); each gets cores/N torch threads unless --threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "torch intra-op threads (default: libtorch's)")
      ->check(CLI::Range(1, 256));
  cmd->add_option(
      "--suite", o->suite,
      "run the world's benchmark suite (tabletop: instruct, bell) with --policy CKPT or "
      "--policy expert (bell also: detector); writes results.json, report.md and failures/*.gif to "
      "--out");
  cmd->add_option("--episodes-per-template,--episodes", o->suite_config.episodes_per_template,
                  "--suite: episodes per task template (bell: per plain category — positive, "
                  "positive_distractors, silence, distractors)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--templates-per-category", o->suite_config.templates_per_category,
                  "--suite: run only the first K templates of each category (0 = all)")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  cmd->add_option("--categories", o->suite_config.categories,
                  "--suite: run only these categories (comma-separated, e.g. atomic,negation)")
      ->delimiter(',');
  cmd->add_option("--episodes-per-class", o->suite_config.episodes_per_class,
                  "--suite bell: episodes per adversarial class (each distractor sound alone)")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  cmd->add_flag("--think", o->suite_config.think,
                "--suite: think before acting (the policy answers the instruction, then acts on "
                "instruction + response; docs/instruct.md)");
  cmd->add_option("--think-every", o->suite_config.think_every,
                  "--suite --think: reason every N policy calls, the response cached between")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--latent-every", o->suite_config.latent_every,
                  "--suite: latent-action caching, the prefix re-encoded every N policy calls "
                  "(the action expert runs at every call)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--env-setting", o->env_settings,
                  "--suite: a world setting NAME=VALUE for every episode (tabletop: "
                  "bell_episode_s=8, graspables=1, speech_bank=DIR); repeatable");
  cmd->add_option("--speech-bank", o->suite_config.speech_bank,
                  "--suite: a speech bank (`vla sounds --speech N --out DIR` writes "
                  "DIR/speech_bank) the microphone plays speech from; bell then adds "
                  "adversarial_speech");
  cmd->add_option("--failure-gifs", o->suite_config.failure_gifs,
                  "--suite: GIFs of the first N failed episodes")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_flag("--shard-only", o->shard_only,
                "(set by --workers for its ranks) write this rank's shard to OUT/shards/ and "
                "leave the merge to the launcher")
      ->group("");
  cmd->callback([o] { run_eval(*o); });
}

}  // namespace vla::app
