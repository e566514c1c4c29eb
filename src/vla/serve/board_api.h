// BoardApi / BoardServer: the training dashboard behind `vla board RUNS_DIR` (docs/board.md).
//
// A run is a folder with a metrics.jsonl (src/vla/train/metrics_log.h); RUNS_DIR may be a run
// itself, else its runs are found up to three levels down (never inside a run or through a
// symbolic link). Each metrics.jsonl is read incrementally: the bytes past the last complete
// line read are parsed on the next request, a line without its '\n' yet waits for it, and a
// line that is not a JSON object with a numeric "step" (and numeric metrics) is skipped and
// counted, never an error. A file that shrank or was replaced (a resumed run rewrites it) is
// read again from the start, under a new "generation".
//
// Endpoints (JSON; /v1/ ones need the token when one is set):
//   GET /v1/runs                           {"runs": [{"name", "points", "malformed",
//                                           "last_step", "stages", "generation"}]}
//   GET /v1/runs/metrics?run=NAME&since=N  the run's records from index N on, at most
//                                          kMaxRecordsPerPage: {"run", "since", "next",
//                                          "total", "malformed", "generation", "records"}
//   GET / (board.html) and the web assets; GET /healthz.
// A run name is its folder relative to RUNS_DIR ("sweep/a"; RUNS_DIR's own name when it is the
// run). A name with "..", a leading '/', a backslash or a NUL is refused with 400 naming it; a
// name that is no run under RUNS_DIR answers 404 naming it. Nothing outside RUNS_DIR is read.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/serve/page_server.h"
#include "vla/serve/router.h"

namespace vla::serve {

class BoardApi {
 public:
  static constexpr std::int64_t kMaxRecordsPerPage = 5000;

  // Throws vla::Error (invalid argument) when `runs_dir` is not a directory.
  explicit BoardApi(std::filesystem::path runs_dir);

  // Run name → folder, scanned afresh (runs appear while the board is open).
  std::map<std::string, std::filesystem::path> find_runs() const;
  nlohmann::json runs() const;
  // Throws BoardApi::NotFound for an unknown run, vla::Error for a refused name.
  nlohmann::json metrics(const std::string& run, std::int64_t since) const;
  Router make_router() const;

  struct NotFound {
    std::string message;
  };

 private:
  struct RunCache {
    std::uintmax_t offset = 0;  // bytes consumed (complete lines)
    std::int64_t malformed = 0;
    std::int64_t generation = 0;
    std::uint64_t inode = 0;  // of the file read, to see it replaced
    std::vector<nlohmann::json> records;
  };
  // Reads what was appended to `folder`/metrics.jsonl since the last call; holds mutex_.
  RunCache& refresh(const std::string& name, const std::filesystem::path& folder) const;

  std::filesystem::path runs_dir_;
  mutable std::mutex mutex_;
  mutable std::map<std::string, RunCache> cache_;
  mutable std::int64_t generations_ = 0;
};

// The dashboard's HTTP server: BoardApi's router on HttpServer (page_server.h).
using BoardServer = PageServer<BoardApi>;

}  // namespace vla::serve
