#include "vla/serve/board_api.h"

#include <sys/stat.h>

#include <charconv>
#include <fstream>

#include "vla/core/error.h"
#include "vla/serve/web_routes.h"

namespace vla::serve {

namespace fs = std::filesystem;

namespace {

constexpr const char* kMetricsFile = "metrics.jsonl";
constexpr const char* kNumericKeys[] = {"loss",      "val_loss",       "lr",
                                        "grad_norm", "examples_per_s", "comm_share"};
constexpr int kMaxScanDepth = 2;  // runs at RUNS_DIR/a, RUNS_DIR/a/b, RUNS_DIR/a/b/c

// One metrics.jsonl line as the board's record, or null when it is malformed.
nlohmann::json parse_record(const std::string& line) {
  nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return nullptr;
  const auto step = j.find("step");
  if (step == j.end() || !step->is_number()) return nullptr;
  nlohmann::json r = {{"step", step->get<double>()}};
  if (step->is_number_integer()) r["step"] = step->get<std::int64_t>();
  const auto stage = j.find("stage");
  if (stage != j.end()) {
    if (!stage->is_string()) return nullptr;
    r["stage"] = *stage;
  } else {
    r["stage"] = "";
  }
  for (const char* key : kNumericKeys) {
    const auto v = j.find(key);
    if (v == j.end()) continue;
    if (!v->is_number()) return nullptr;
    r[key] = *v;
  }
  return r;
}

// Refuses names that could leave RUNS_DIR (400); which names exist is decided by the scan.
void check_run_name(const std::string& name) {
  const auto refuse = [&name](const char* why) {
    throw_invalid_argument("run name '" + name + "' refused: " + why);
  };
  if (name.empty()) refuse("empty");
  if (name.front() == '/') refuse("absolute path");
  if (name.find('\\') != std::string::npos) refuse("backslash");
  if (name.find('\0') != std::string::npos) refuse("NUL byte");
  for (const fs::path& part : fs::path(name)) {
    if (part == "..") refuse("path traversal ('..')");
  }
}

std::int64_t parse_since(const Request& request) {
  const auto it = request.query.find("since");
  if (it == request.query.end() || it->second.empty()) return 0;
  std::int64_t since = 0;
  const char* end = it->second.data() + it->second.size();
  const auto [ptr, ec] = std::from_chars(it->second.data(), end, since);
  if (ec != std::errc() || ptr != end || since < 0) {
    throw_invalid_argument("since='" + it->second + "' is not a record index (0, 1, ...)");
  }
  return since;
}

std::uint64_t inode_of(const fs::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return 0;
  return static_cast<std::uint64_t>(st.st_ino);
}

}  // namespace

BoardApi::BoardApi(fs::path runs_dir) : runs_dir_(std::move(runs_dir)) {
  std::error_code ec;
  if (!fs::is_directory(runs_dir_, ec)) {
    throw_invalid_argument("'" + runs_dir_.string() + "' is not a directory of training runs");
  }
}

std::map<std::string, fs::path> BoardApi::find_runs() const {
  std::map<std::string, fs::path> out;
  std::error_code ec;
  if (fs::is_regular_file(runs_dir_ / kMetricsFile, ec)) {
    fs::path abs = fs::weakly_canonical(fs::absolute(runs_dir_), ec);
    std::string name = abs.filename().string();
    out[name.empty() ? std::string("run") : name] = runs_dir_;
    return out;
  }
  fs::recursive_directory_iterator it(runs_dir_, fs::directory_options::skip_permission_denied, ec);
  for (const fs::recursive_directory_iterator end; !ec && it != end; it.increment(ec)) {
    const fs::directory_entry& entry = *it;
    std::error_code e;
    if (entry.is_symlink(e) || !entry.is_directory(e) ||
        entry.path().filename().string().starts_with(".")) {
      it.disable_recursion_pending();
      continue;
    }
    const fs::path file = entry.path() / kMetricsFile;
    if (fs::is_regular_file(file, e) && !fs::is_symlink(file, e)) {
      out[entry.path().lexically_relative(runs_dir_).generic_string()] = entry.path();
      it.disable_recursion_pending();  // a run's own folders (checkpoints) hold no runs
      continue;
    }
    if (it.depth() >= kMaxScanDepth) it.disable_recursion_pending();
  }
  return out;
}

BoardApi::RunCache& BoardApi::refresh(const std::string& name, const fs::path& folder) const {
  const fs::path file = folder / kMetricsFile;
  RunCache& c = cache_[name];
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  const std::uintmax_t now_size = ec ? 0 : size;
  const std::uint64_t inode = inode_of(file);
  if (now_size < c.offset || (c.inode != 0 && inode != c.inode)) {
    c = RunCache{};  // rewritten (a resumed run) or removed: read again from the start
    c.generation = ++generations_;
  }
  c.inode = inode;
  if (now_size == c.offset) return c;
  std::ifstream in(file, std::ios::binary);
  if (!in) return c;
  in.seekg(static_cast<std::streamoff>(c.offset));
  std::string chunk(static_cast<std::size_t>(now_size - c.offset), '\0');
  in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  chunk.resize(static_cast<std::size_t>(in.gcount()));
  const std::size_t last = chunk.rfind('\n');
  if (last == std::string::npos) return c;  // a line still being written
  std::size_t begin = 0;
  while (begin <= last) {
    const std::size_t nl = chunk.find('\n', begin);
    std::string line = chunk.substr(begin, nl - begin);
    begin = nl + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    nlohmann::json record = parse_record(line);
    if (record.is_null()) {
      ++c.malformed;
    } else {
      c.records.push_back(std::move(record));
    }
  }
  c.offset += last + 1;
  return c;
}

nlohmann::json BoardApi::runs() const {
  nlohmann::json list = nlohmann::json::array();
  const auto found = find_runs();
  std::lock_guard lock(mutex_);
  for (const auto& [name, folder] : found) {
    const RunCache& c = refresh(name, folder);
    nlohmann::json stages = nlohmann::json::array();
    for (const nlohmann::json& r : c.records) {
      if (stages.empty() || stages.back() != r["stage"]) stages.push_back(r["stage"]);
    }
    nlohmann::json last_step = c.records.empty() ? nlohmann::json() : c.records.back()["step"];
    list.push_back({{"name", name},
                    {"points", c.records.size()},
                    {"malformed", c.malformed},
                    {"last_step", last_step},
                    {"stages", stages},
                    {"generation", c.generation}});
  }
  return {{"runs_dir", runs_dir_.string()}, {"runs", list}};
}

nlohmann::json BoardApi::metrics(const std::string& run, std::int64_t since) const {
  check_run_name(run);
  const auto found = find_runs();
  const auto it = found.find(run);
  if (it == found.end()) throw NotFound{"no run '" + run + "' under the runs directory"};
  std::lock_guard lock(mutex_);
  const RunCache& c = refresh(run, it->second);
  const auto total = static_cast<std::int64_t>(c.records.size());
  const std::int64_t from = std::min(since, total);
  const std::int64_t to = std::min(total, from + kMaxRecordsPerPage);
  nlohmann::json records = nlohmann::json::array();
  for (std::int64_t i = from; i < to; ++i)
    records.push_back(c.records[static_cast<std::size_t>(i)]);
  return {{"run", run},
          {"since", from},
          {"next", to},
          {"total", total},
          {"malformed", c.malformed},
          {"generation", c.generation},
          {"records", std::move(records)}};
}

Router BoardApi::make_router() const {
  Router r;
  add_web_asset_routes(r, "/board.html");
  r.add({"GET", "/healthz",
         [](const Request&) {
           return json_value_response({{"status", "ok"}});
         },
         false, false});
  r.add({"GET", "/v1/runs", [this](const Request&) { return json_value_response(runs()); }, false,
         true});
  r.add({"GET", "/v1/runs/metrics",
         [this](const Request& req) {
           const auto run = req.query.find("run");
           if (run == req.query.end()) return error_response(400, "missing ?run=NAME");
           const std::int64_t since = parse_since(req);
           try {
             return json_value_response(metrics(run->second, since));
           } catch (const NotFound& e) {
             return error_response(404, e.message);
           }
         },
         false, true});
  return r;
}

}  // namespace vla::serve
