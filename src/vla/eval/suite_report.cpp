#include "vla/eval/suite_report.h"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <sstream>

#include "vla/core/config_json.h"
#include "vla/core/file_io.h"
#include "vla/sim/gif_writer.h"

namespace vla::eval {
namespace {

nlohmann::json rate_json(const RateResult& r) {
  return {{"group", r.group},
          {"episodes", r.episodes},
          {"count", r.count},
          {"rate", r.rate()},
          {"ci95", {r.ci.lo, r.ci.hi}}};
}

nlohmann::json category_json(const CategoryResult& c) {
  nlohmann::json subgoals = nlohmann::json::array();
  for (const RateResult& g : c.subgoals) subgoals.push_back(rate_json(g));
  return {{"category", c.category},           {"templates", c.templates},
          {"episodes", c.episodes},           {"successes", c.successes},
          {"success_rate", c.success_rate()}, {"success_ci95", {c.success_ci.lo, c.success_ci.hi}},
          {"mean_steps", c.mean_steps},       {"subgoals", subgoals}};
}

std::string percent_spaced(double x) {
  char b[16];
  std::snprintf(b, sizeof b, "%.1f %%", 100.0 * x);
  return b;
}

std::string category_row(const CategoryResult& c) {
  char steps[16];
  std::snprintf(steps, sizeof steps, "%.1f", c.mean_steps);
  return "| " + c.category + " | " + std::to_string(c.templates) + " | " +
         std::to_string(c.successes) + "/" + std::to_string(c.episodes) + " | " +
         percent_spaced(c.success_rate()) + " | " + percent_spaced(c.success_ci.lo) + " – " +
         percent_spaced(c.success_ci.hi) + " | " + steps + " |\n";
}

std::string seconds(double s) {
  char b[24];
  std::snprintf(b, sizeof b, "%.2f s", s);
  return b;
}

nlohmann::json cue_json(const CueResult& c) {
  nlohmann::json per = nlohmann::json::array();
  for (const RateResult& r : c.false_starts) per.push_back(rate_json(r));
  return {{"positive_success", rate_json(c.positive_success)},
          {"positive_false_starts", rate_json(c.positive_false_starts)},
          {"negative_false_starts", rate_json(c.negative_false_starts)},
          {"false_starts_per_category", per},
          {"reaction_s",
           {{"episodes", c.reactions},
            {"median", c.reaction_median_s},
            {"p90", c.reaction_p90_s},
            {"max", c.reaction_max_s}}},
          {"motion_rule", {{"action_tolerance", kMotionActionTolerance}, {"speed", kMotionSpeed}}}};
}

std::string rate_row(const std::string& label, const RateResult& r) {
  return "| " + label + " | " + std::to_string(r.count) + "/" + std::to_string(r.episodes) + " | " +
         percent_spaced(r.rate()) + " | " + percent_spaced(r.ci.lo) + " – " +
         percent_spaced(r.ci.hi) + " |\n";
}

// One row per category, one column per subgoal name (in the overall result's order): the
// partial credit a 0 % success rate hides.
void subgoal_markdown(std::ostringstream& md, const SuiteResult& r) {
  if (r.overall.subgoals.empty()) return;
  md << "\n## Subgoals\n\nEpisodes that reached each stage of their task's first step "
        "(World::judge; the world's docs give the rule for each).\n\n| category |";
  std::string rule = "|---|";
  for (const RateResult& g : r.overall.subgoals) {
    md << " " << g.group << " |";
    rule += "---|";
  }
  md << "\n" << rule << "\n";
  std::vector<CategoryResult> rows = r.categories;
  rows.push_back(r.overall);
  for (const CategoryResult& c : rows) {
    md << "| " << c.category << " |";
    for (const RateResult& g : r.overall.subgoals) {
      auto it = std::find_if(c.subgoals.begin(), c.subgoals.end(),
                             [&](const RateResult& x) { return x.group == g.group; });
      if (it == c.subgoals.end()) {
        md << " – |";
      } else {
        md << " " << it->count << "/" << it->episodes << " (" << percent_spaced(it->rate())
           << ") |";
      }
    }
    md << "\n";
  }
}

void cue_markdown(std::ostringstream& md, const SuiteResult& r) {
  const CueResult& c = r.cue;
  char reaction[160];
  std::snprintf(reaction, sizeof reaction,
                "reaction time (first motion − bell onset, %d positives that moved after it): "
                "median %.2f s, p90 %.2f s, max %.2f s",
                c.reactions, c.reaction_median_s, c.reaction_p90_s, c.reaction_max_s);
  md << "\n## Cue metrics\n\n"
     << "Motion: an action more than " << kMotionActionTolerance
     << " from the hold pose at reset, or a joint speed over " << kMotionSpeed
     << " rad/s. A false start is motion before the cue (positives) or any motion without "
        "one (negatives).\n\n"
     << "| metric | count | rate | 95 % CI (Wilson) |\n|---|---|---|---|\n"
     << rate_row("success on positives", c.positive_success)
     << rate_row("false starts, positives (before the bell)", c.positive_false_starts)
     << rate_row("false starts, negatives (any motion)", c.negative_false_starts);
  for (const RateResult& f : c.false_starts) md << rate_row("false starts, " + f.group, f);
  md << "\n- " << reaction << "\n";
}

// The episodes' readout errors (SuiteEpisodeResult::readout_error) averaged per target over the
// episodes that have them and whose success is `success` (any when unset); empty when none.
std::vector<double> mean_readout_error(const SuiteResult& r,
                                       std::optional<bool> success = std::nullopt) {
  std::vector<double> sum;
  int n = 0;
  for (const SuiteEpisodeResult& e : r.episodes) {
    if (e.readout_error.empty() || (success && e.success != *success)) continue;
    sum.resize(e.readout_error.size(), 0.0);
    for (std::size_t d = 0; d < sum.size(); ++d) sum[d] += e.readout_error[d];
    ++n;
  }
  for (double& v : sum) v /= n;
  return sum;
}

void readout_markdown(std::ostringstream& md, const SuiteResult& r) {
  const std::vector<double> all = mean_readout_error(r);
  if (all.empty()) return;
  auto row = [&md](const std::string& label, const std::vector<double>& v) {
    if (v.empty()) return;
    md << "| " << label << " |";
    for (double x : v) {
      char cell[32];
      std::snprintf(cell, sizeof cell, " %.4f |", x);
      md << cell;
    }
    md << "\n";
  };
  md << "\n## Auxiliary readout on the policy's own frames\n\n"
     << "Mean |readout − target| per auxiliary target (the targets' units) over each episode's "
        "policy calls, then over episodes.\n\n| episodes |";
  for (std::size_t d = 0; d < all.size(); ++d) md << " target " << d << " |";
  md << "\n|---|";
  for (std::size_t d = 0; d < all.size(); ++d) md << "---|";
  md << "\n";
  row("all", all);
  row("successes", mean_readout_error(r, true));
  row("failures", mean_readout_error(r, false));
}

}  // namespace

nlohmann::json suite_results_json(const SuiteResult& r, const std::string& policy) {
  nlohmann::json categories = nlohmann::json::array();
  for (const CategoryResult& c : r.categories) categories.push_back(category_json(c));
  nlohmann::json templates = nlohmann::json::array();
  for (const sim::SuiteTemplate& t : r.templates) {
    templates.push_back({{"id", t.id},
                         {"category", t.category},
                         {"family", t.family},
                         {"template_index", t.template_index},
                         {"held_out", t.held_out},
                         {"text", t.text}});
  }
  nlohmann::json episodes = nlohmann::json::array();
  for (const SuiteEpisodeResult& e : r.episodes) {
    episodes.push_back({{"category", e.category},
                        {"template_id", e.template_id},
                        {"instruction", e.instruction},
                        {"seed", e.seed},
                        {"held_out", e.held_out},
                        {"success", e.success},
                        {"truncated", e.truncated},
                        {"steps", e.steps},
                        {"rejected", e.rejected},
                        {"gif", e.gif.empty() ? "" : "failures/" + e.gif}});
    if (!e.subgoals.empty()) {
      nlohmann::json goals = nlohmann::json::array();
      for (const sim::Subgoal& g : e.subgoals) {
        goals.push_back({{"name", g.name}, {"done", g.done}, {"value", g.value}});
      }
      episodes.back()["subgoals"] = goals;
    }
    if (r.config.think) episodes.back()["thought"] = e.thought;
    if (!e.readout_error.empty()) episodes.back()["readout_error"] = e.readout_error;
    if (r.cued) {
      episodes.back()["cue_s"] = e.cue_s;
      episodes.back()["first_motion_s"] = e.first_motion_s;
      episodes.back()["first_motion_rule"] = e.first_motion_rule;
      episodes.back()["false_start"] = e.false_start;
      episodes.back()["reaction_s"] = e.reaction_s();
    }
  }
  nlohmann::json j = {{"format", "libvla-suite"},
                      {"format_version", 1},
                      {"policy", policy},
                      {"driver", r.driver},
                      {"world", r.world},
                      {"suite", r.suite},
                      {"description", r.description},
                      {"success_rule", r.success_rule},
                      {"interface", r.interface},
                      {"config", config::to_json(r.config)},
                      {"template_count", r.templates.size()},
                      {"categories", categories},
                      {"overall", category_json(r.overall)},
                      {"templates", templates},
                      {"episodes", episodes}};
  if (r.cued) j["cue"] = cue_json(r.cue);
  if (const std::vector<double> readout = mean_readout_error(r); !readout.empty()) {
    j["readout_error"] = readout;
  }
  if (!r.notes.empty()) j["notes"] = r.notes;
  return j;
}

std::string suite_markdown(const SuiteResult& r, const std::string& policy) {
  std::ostringstream md;
  md << "# Benchmark suite `" << r.suite << "` (" << r.world << " world)\n\n"
     << r.description << ".\n\n- policy: `" << policy << "` (" << r.driver << ", "
     << r.interface << ")\n- " << r.templates.size() << " task templates, "
     << r.config.episodes_per_template << " episode(s) each"
     << (r.cued ? " (adversarial classes: " + std::to_string(r.config.episodes_per_class) + ")"
                : std::string())
     << ", seed " << r.config.seed << "\n- success = " << r.success_rule << "\n";
  for (const std::string& note : r.notes) md << "- note: " << note << "\n";
  md << "\n"
     << "| category | templates | successes | success | 95 % CI (Wilson) | mean steps |\n"
     << "|---|---|---|---|---|---|\n";
  for (const CategoryResult& c : r.categories) md << category_row(c);
  md << category_row(r.overall);
  subgoal_markdown(md, r);
  readout_markdown(md, r);
  if (r.cued) cue_markdown(md, r);
  if (!r.failures.empty()) {
    md << "\n## Failures (first " << r.failures.size() << ")\n\n";
    for (const FailureClip& f : r.failures) {
      const SuiteEpisodeResult& e = r.episodes[f.episode];
      md << "- `" << e.template_id << "` seed " << e.seed << ": \"" << e.instruction << "\"";
      if (r.config.think) md << ", thought \"" << e.thought << "\"";
      if (r.cued) {
        md << " (bell " << (e.positive() ? seconds(e.cue_s) : "none") << ", first motion "
           << (e.first_motion_s >= 0 ? seconds(e.first_motion_s) + " by " + e.first_motion_rule
                                     : "never")
           << ")" << (e.false_start ? ", false start" : "");
      }
      for (const sim::Subgoal& g : e.subgoals) {
        char value[32];
        std::snprintf(value, sizeof value, "%.3g", g.value);
        md << (&g == &e.subgoals.front() ? " (" : ", ") << g.name << " " << (g.done ? "yes" : "no")
           << " at " << value << (&g == &e.subgoals.back() ? ")" : "");
      }
      md << " — [failures/" << e.gif << "](failures/" << e.gif << ")\n";
    }
  }
  return md.str();
}

std::vector<std::filesystem::path> write_suite_report(const std::filesystem::path& out_dir,
                                                      const SuiteResult& r,
                                                      const std::string& policy) {
  std::filesystem::create_directories(out_dir);
  std::vector<std::filesystem::path> written;
  auto put = [&](const std::filesystem::path& name, const std::string& bytes) {
    write_file_atomic(out_dir / name, bytes);
    written.push_back(out_dir / name);
  };
  put("results.json", suite_results_json(r, policy).dump(2) + "\n");
  put("report.md", suite_markdown(r, policy));
  for (const FailureClip& f : r.failures) {
    if (f.frames.empty()) continue;
    sim::GifWriter gif(f.frames[0].width, f.frames[0].height, 10 * r.config.gif_frame_every);
    for (const Image& frame : f.frames) {
      if (frame.width == f.frames[0].width && frame.height == f.frames[0].height) {
        gif.add_frame(frame);
      }
    }
    put(std::filesystem::path("failures") / r.episodes[f.episode].gif, gif.finish());
  }
  return written;
}

}  // namespace vla::eval
