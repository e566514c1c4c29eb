// The report of a benchmark-suite run (suite_eval.h), written into one directory:
//   results.json   format "libvla-suite", format_version 1: the config, per-category success
//                  with Wilson 95 % intervals, the overall row, every template and episode
//   report.md      the per-category table (and the overall row), the success rule, the failures
//   failures/*.gif the first config.failure_gifs failed episodes (colour cameras side by side)
// Every file is written atomically.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/eval/suite_eval.h"

namespace vla::eval {

// `policy` names what drove the episodes (a checkpoint directory or "expert").
nlohmann::json suite_results_json(const SuiteResult& result, const std::string& policy);
std::string suite_markdown(const SuiteResult& result, const std::string& policy);

// Returns the paths written, results.json first.
std::vector<std::filesystem::path> write_suite_report(const std::filesystem::path& out_dir,
                                                      const SuiteResult& result,
                                                      const std::string& policy);

}  // namespace vla::eval
