#include "eval_suite.h"

#include <cstdio>
#include <iostream>
#include <memory>

#include "vla/core/progress.h"
#include "vla/eval/cue_baselines.h"
#include "vla/eval/suite_report.h"
#include "vla/policy/policy.h"

namespace vla::app {

void run_suite_eval(const std::string& policy_arg, const eval::SuiteEvalConfig& config,
                    const std::string& out_dir) {
  config.validate();
  const bool expert = policy_arg == kExpertPolicy;
  const bool detector = policy_arg == eval::kBellDetectorPolicy;
  std::shared_ptr<const policy::Policy> policy;
  if (!expert && !detector) policy = policy::Policy::load(policy_arg);
  std::unique_ptr<ProgressBar> bar;
  int successes = 0;
  auto on_episode = [&](int done, int total, const eval::SuiteEpisodeResult& e) {
    if (!bar) bar = std::make_unique<ProgressBar>("episodes", total);
    successes += e.success ? 1 : 0;
    bar->set_field("success%", 100.0 * successes / done);
    bar->advance();
  };
  const eval::SuiteResult r = expert     ? eval::run_suite_expert(config, on_episode)
                              : detector ? eval::run_suite_bell_detector(config, on_episode)
                                         : eval::run_suite_policy(*policy, config, on_episode);
  if (bar) bar->finish();
  std::cout << eval::suite_markdown(r, policy_arg);
  const auto files = eval::write_suite_report(out_dir, r, policy_arg);
  std::printf("wrote %zu files to %s (results.json, report.md, %zu failure GIFs)\n", files.size(),
              out_dir.c_str(), r.failures.size());
}

}  // namespace vla::app
