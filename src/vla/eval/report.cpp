#include "vla/eval/report.h"

#include <cstdio>
#include <sstream>
#include <type_traits>

#include "vla/core/config_json.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/plot.h"
#include "vla/eval/command_category.h"
#include "vla/eval/failure_classes.h"
#include "vla/sim/gif_writer.h"
#include "vla/sim/registry.h"

namespace vla::eval {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}
std::string pct(double v) {
  return fmt("%.1f%%", 100.0 * v);
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

// A table kept as cells so Markdown and HTML render the same content.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string markdown() const {
    std::string s = "|";
    for (const auto& h : header) s += " " + h + " |";
    s += "\n|";
    for (std::size_t i = 0; i < header.size(); ++i) s += "---|";
    s += "\n";
    for (const auto& r : rows) {
      s += "|";
      for (const auto& c : r) s += " " + c + " |";
      s += "\n";
    }
    return s;
  }
  std::string html() const {
    std::string s = "<table>\n<tr>";
    for (const auto& h : header) s += "<th>" + html_escape(h) + "</th>";
    s += "</tr>\n";
    for (const auto& r : rows) {
      s += "<tr>";
      for (const auto& c : r) s += "<td>" + html_escape(c) + "</td>";
      s += "</tr>\n";
    }
    return s + "</table>\n";
  }
};

nlohmann::json group_json(const GroupStats& g) {
  return {{"paraphrases", g.paraphrases},     {"layouts", g.layout},
          {"episodes", g.episodes},           {"successes", g.successes},
          {"success_rate", g.success_rate()}, {"success_ci95", {g.success_ci.lo, g.success_ci.hi}},
          {"mean_steps", g.mean_steps},       {"mean_steps_success", g.mean_steps_success},
          {"collisions", g.collisions},       {"collision_episodes", g.collision_episodes},
          {"wrong_target", g.wrong_target},   {"wrong_target_rate", g.wrong_target_rate()},
          {"rejected_actions", g.rejected}};
}

Table closed_loop_table(const ClosedLoopResult& r) {
  Table t{{"paraphrases", "layouts", "episodes", "success", "95% CI (Wilson)", "mean steps",
           "mean steps (success)", "collisions (episodes)", "wrong target", "rejected actions"},
          {}};
  for (const auto& g : r.groups) {
    t.rows.push_back(
        {g.paraphrases, g.layout, std::to_string(g.episodes),
         pct(g.success_rate()) + " (" + std::to_string(g.successes) + ")",
         pct(g.success_ci.lo) + " - " + pct(g.success_ci.hi), fmt("%.1f", g.mean_steps),
         g.successes > 0 ? fmt("%.1f", g.mean_steps_success) : "-",
         std::to_string(g.collisions) + " (" + std::to_string(g.collision_episodes) + ")",
         pct(g.wrong_target_rate()), std::to_string(g.rejected)});
  }
  return t;
}

Table offline_summary_table(const OfflineResult& r) {
  return Table{
      {"metric", "value"},
      {{"test frames", std::to_string(r.test_frames) + " of " + std::to_string(r.dataset_frames)},
       {"samples per frame (k)", std::to_string(r.config.samples)},
       {"sampling temperature", fmt("%.2f", r.temperature)},
       {"JSON validity", pct(r.json_validity())},
       {"label-consistent samples",
        pct(r.total_samples ? double(r.valid_samples) / r.total_samples : 0.0)},
       {"category accuracy", pct(r.overall.accuracy())},
       {"exact command match",
        pct(r.samples.empty() ? 0.0 : double(r.exact_matches) / r.samples.size())},
       {"mean Riemannian distance", fmt("%.3f", r.mean_riemannian)},
       {"mean abs distance error (m)", fmt("%.3f", r.mean_abs_distance_error_m)},
       {"mean abs rotation error (deg)", fmt("%.2f", r.mean_abs_rotation_error_deg)}}};
}

Table category_table(const OfflineResult& r) {
  Table t{{"label category", "frames", "correct", "accuracy"}, {}};
  for (const char* c : kCommandCategories) {
    const CategoryAccuracy& a = r.per_category.at(c);
    t.rows.push_back(
        {c, std::to_string(a.n), std::to_string(a.correct), a.n > 0 ? pct(a.accuracy()) : "-"});
  }
  return t;
}

}  // namespace

nlohmann::json episode_json(const EpisodeResult& e) {
  return {{"target", e.target},
          {"instruction", e.instruction},
          {"paraphrases", e.paraphrases},
          {"layout", e.layout},
          {"room", e.room},
          {"seed", e.seed},
          {"success", e.success},
          {"stopped", e.stopped},
          {"truncated", e.truncated},
          {"wrong_target", e.wrong_target_name},
          {"steps", e.steps},
          {"collisions", e.collisions},
          {"rejected_actions", e.rejected},
          {"final_distance_m", e.final_distance_m},
          {"final_bearing_deg", e.final_bearing_deg}};
}

nlohmann::json results_json(const EvalRun& run) {
  nlohmann::json j = {{"format", "libvla-eval"},
                      {"format_version", 1},
                      {"policy", run.policy_dir},
                      {"head", run.head},
                      {"seed", run.seed}};
  if (run.qa) {
    const QaEvalResult& q = *run.qa;
    nlohmann::json kinds = nlohmann::json::object();
    for (const auto& [kind, a] : q.per_kind) {
      kinds[kind] = {{"rows", a.n}, {"correct", a.correct}, {"accuracy", a.accuracy()}};
    }
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& x : q.samples) {
      samples.push_back({{"image", x.image_file_name},
                         {"question", x.question},
                         {"answer", x.answer},
                         {"prediction", x.prediction},
                         {"correct", x.correct}});
    }
    j["qa"] = {{"qa_dir", q.qa_dir.string()},
               {"rows", q.overall.n},
               {"exact_match_accuracy", q.overall.accuracy()},
               {"per_kind", kinds},
               {"samples", samples}};
  }
  if (run.offline) {
    const OfflineResult& o = *run.offline;
    nlohmann::json cats = nlohmann::json::object();
    for (const auto& [name, a] : o.per_category) {
      cats[name] = {{"frames", a.n}, {"correct", a.correct}, {"accuracy", a.accuracy()}};
    }
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& s : o.samples) {
      samples.push_back({{"image", s.image_file_name},
                         {"instruction", s.instruction},
                         {"label", s.label},
                         {"prediction", s.prediction},
                         {"label_category", s.label_category},
                         {"predicted_category", s.predicted_category},
                         {"votes", s.votes},
                         {"schema_valid_samples", s.schema_valid},
                         {"valid_samples", s.valid_samples},
                         {"riemannian", s.riemannian},
                         {"distance_error_m", s.distance_error_m},
                         {"rotation_error_deg", s.rotation_error_deg}});
    }
    j["offline"] = {{"frames_dir", o.frames_dir.string()},
                    {"config", config::to_json(o.config)},
                    {"temperature", o.temperature},
                    {"dataset_frames", o.dataset_frames},
                    {"test_frames", o.test_frames},
                    {"json_validity", o.json_validity()},
                    {"label_consistent_rate",
                     o.total_samples ? double(o.valid_samples) / o.total_samples : 0.0},
                    {"category_accuracy", o.overall.accuracy()},
                    {"per_category", cats},
                    {"exact_matches", o.exact_matches},
                    {"mean_riemannian", o.mean_riemannian},
                    {"mean_abs_distance_error_m", o.mean_abs_distance_error_m},
                    {"mean_abs_rotation_error_deg", o.mean_abs_rotation_error_deg},
                    {"samples", samples}};
  }
  if (run.closed_loop) {
    const ClosedLoopResult& c = *run.closed_loop;
    nlohmann::json groups = nlohmann::json::array(), episodes = nlohmann::json::array();
    for (const auto& g : c.groups) groups.push_back(group_json(g));
    for (const auto& e : c.episodes) {
      episodes.push_back(episode_json(e));
    }
    const FailureCounts f = classify_failures(c.episodes, c.config);
    const nlohmann::json failures = {{"failed", f.failed},
                                     {"wrong_target", f.wrong_target},
                                     {"timed_out", f.timed_out},
                                     {"timed_out_collided", f.timed_out_collided},
                                     {"stopped_far", f.stopped_far},
                                     {"stopped_not_facing", f.stopped_not_facing},
                                     {"failed_with_collisions", f.failed_with_collisions}};
    j["closed_loop"] = {{"interface", c.interface},
                        {"config", config::to_json(c.config)},
                        {"groups", groups},
                        {"failures", failures},
                        {"episodes", episodes}};
  }
  return j;
}

std::vector<std::filesystem::path> write_report(const std::filesystem::path& out_dir,
                                                const EvalRun& run) {
  std::filesystem::create_directories(out_dir);
  std::vector<std::filesystem::path> written;
  auto put = [&](const std::string& name, const std::string& bytes) {
    write_file_atomic(out_dir / name, bytes);
    written.push_back(out_dir / name);
  };
  // Model-written text (QA answers) may be invalid UTF-8: such bytes become U+FFFD rather than
  // losing the whole report.
  put("results.json",
      results_json(run).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");

  std::vector<std::pair<std::string, std::string>> images;  // file, caption
  auto png = [&](const std::string& name, const Image& img, const std::string& caption) {
    write_png(out_dir / name, img);
    written.push_back(out_dir / name);
    images.emplace_back(name, caption);
  };

  std::ostringstream md, html;
  md << "# Evaluation report\n\n- policy: `" << run.policy_dir << "` (head `" << run.head
     << "`)\n- seed: " << run.seed << "\n\n";
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>libvla evaluation</title>\n"
          "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
          "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;"
          "padding:3px 8px;text-align:right}th{background:#eee}img{max-width:100%}</style>"
          "</head><body>\n<h1>Evaluation report</h1>\n<p>policy: <code>"
       << html_escape(run.policy_dir) << "</code> (head <code>" << html_escape(run.head)
       << "</code>), seed " << run.seed << "</p>\n";

  if (run.closed_loop) {
    const ClosedLoopResult& c = *run.closed_loop;
    const Table t = closed_loop_table(c);
    const sim::World& world =
        sim::find_world(c.config.world.empty() ? sim::world_names().front() : c.config.world);
    const std::string rule =
        world.success_rule({c.config.arrival.radius_m, c.config.arrival.facing_deg});
    md << "## Closed loop (" << world.name() << " world, " << c.interface << " interface)\n\n"
       << c.config.episodes_per_target << " episodes per target; success = " << rule
       << " within the step budget.\n\n"
       << t.markdown() << "\n";
    html << "<h2>Closed loop (" << html_escape(world.name()) << " world, "
         << c.interface << " interface)</h2>\n<p>" << c.config.episodes_per_target
         << " episodes per target; success = " << html_escape(rule)
         << " within the step budget.</p>\n"
         << t.html();
    plot::Histogram h{"Closed loop: steps per episode", "steps", {}, 20};
    for (const auto& e : c.episodes) h.values.push_back(e.steps);
    images.clear();
    png("closed_loop_steps.png", plot::render_histogram(h), "Steps per episode");
    if (!c.gif_frames.empty()) {
      sim::GifWriter gif(c.gif_frames[0].width, c.gif_frames[0].height,
                         c.interface == "json" ? 40 : 10);
      for (const Image& f : c.gif_frames) gif.add_frame(f);
      put("episodes.gif", gif.finish());
      images.emplace_back("episodes.gif", "The first episodes: front camera and top-down map");
    }
    for (const auto& [file, caption] : images) {
      md << "![" << caption << "](" << file << ")\n\n";
      html << "<figure><img src=\"" << file << "\"><figcaption>" << html_escape(caption)
           << "</figcaption></figure>\n";
    }
  }

  if (run.qa) {
    const QaEvalResult& q = *run.qa;
    Table t{{"question kind", "rows", "exact match"}, {}};
    for (const auto& [kind, a] : q.per_kind) {
      t.rows.push_back({kind, std::to_string(a.n), pct(a.accuracy())});
    }
    t.rows.push_back({"all", std::to_string(q.overall.n), pct(q.overall.accuracy())});
    md << "## Visual question answering\n\nQA set: `" << q.qa_dir.string()
       << "`, greedy answers, exact match after normalisation.\n\n"
       << t.markdown() << "\n";
    html << "<h2>Visual question answering</h2>\n<p>QA set: <code>"
         << html_escape(q.qa_dir.string())
         << "</code>, greedy answers, exact match after normalisation.</p>\n"
         << t.html();
  }

  if (run.offline) {
    const OfflineResult& o = *run.offline;
    const Table s = offline_summary_table(o), cat = category_table(o);
    md << "## Offline (seed-001 protocol)\n\nFrames: `" << o.frames_dir.string() << "`, test split "
       << o.config.test_fraction << " (seed " << o.config.split_seed
       << "), alpha = " << o.config.alpha << ".\n\n"
       << s.markdown() << "\n"
       << cat.markdown() << "\n";
    html << "<h2>Offline (seed-001 protocol)</h2>\n<p>Frames: <code>"
         << html_escape(o.frames_dir.string()) << "</code>, test split " << o.config.test_fraction
         << " (seed " << o.config.split_seed << "), &alpha; = " << o.config.alpha << ".</p>\n"
         << s.html() << cat.html();
    plot::Histogram d{"Distance error (predicted - label)", "metres", {}, 20};
    plot::Histogram r{"Rotation error (predicted - label)", "degrees", {}, 20};
    plot::Histogram g{
        "Riemannian distance (alpha = " + fmt("%g", o.config.alpha) + ")", "distance", {}, 20};
    for (const auto& x : o.samples) {
      d.values.push_back(x.distance_error_m);
      r.values.push_back(x.rotation_error_deg);
      g.values.push_back(x.riemannian);
    }
    images.clear();
    png("offline_distance_error.png", plot::render_histogram(d), "Distance error histogram");
    png("offline_rotation_error.png", plot::render_histogram(r), "Rotation error histogram");
    png("offline_riemannian.png", plot::render_histogram(g), "Riemannian distance histogram");
    for (const auto& [file, caption] : images) {
      md << "![" << caption << "](" << file << ")\n\n";
      html << "<figure><img src=\"" << file << "\"><figcaption>" << html_escape(caption)
           << "</figcaption></figure>\n";
    }
  }
  html << "</body></html>\n";
  put("report.md", md.str());
  put("report.html", html.str());
  return written;
}

}  // namespace vla::eval
