// ViewApi / ViewServer: the dataset viewer behind `vla view DATASET_DIR` (docs/view.md).
//
// DATASET_DIR is an episode dataset (episodes.hdf5, data/episode_dataset.h), a seed-001 frame
// set (labels.csv + images/, data/frame_dataset.h), a scene QA set (qa.csv + images/,
// data/qa_dataset.h), or a folder holding several of them (`vla record` can write a frame set
// and episodes into one folder). Anything else is refused when the viewer starts.
//
// Nothing is loaded up front. The episode list comes from attributes and shapes only
// (data/episode_summary.h) and is re-read when episodes.hdf5 changes; one episode — the one
// being viewed — is read whole and kept, so scrubbing its frames reads no file; the CSVs are
// parsed once and again when they change. A missing or damaged file answers an error naming
// it (the episode list marks a damaged episode and goes on); the server keeps serving.
//
// Endpoints (JSON unless said; /v1/ ones need the token when one is set):
//   GET /v1/dataset                         {"dir", "kinds", "env_args", "episodes", "frames",
//                                            "qa"} (counts per kind)
//   GET /v1/episodes                        {"count", "env_args", "episodes": [summary]}
//   GET /v1/episode?index=N                 the episode's arrays (episode_view_json.h)
//   GET /v1/episode/frame?index=N&camera=C&t=T[&format=jpeg]
//                                           PNG (default) or JPEG of camera C at step T;
//                                           C = front_depth: the depth colour-mapped
//   GET /v1/episode/audio.wav?index=N       the episode's sound, 16-bit PCM WAV
//   GET /v1/frames?category=&action=&q=&offset=&limit=   frame_browser.h's filter_frames
//   GET /v1/frames/image?name=F             DIR/images/F as stored (PNG / JPEG)
//   GET /v1/qa?q=&offset=&limit=            {"total", "count", "offset", "items": [{"name",
//                                            "question", "answer"}]}
//   GET / (view.html) and the web assets; GET /healthz.
// Bad parameters answer 400, an unknown episode / camera / image 404, an unreadable file 422,
// each {"error": message}.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/data/episode_dataset.h"
#include "vla/data/episode_summary.h"
#include "vla/data/frame_dataset.h"
#include "vla/data/qa_dataset.h"
#include "vla/serve/frame_browser.h"
#include "vla/serve/page_server.h"
#include "vla/serve/router.h"

namespace vla::serve {

// The kinds of dataset in `dir` ("episodes", "frames", "qa"), by the files that mark them.
std::vector<std::string> dataset_kinds(const std::filesystem::path& dir);

class ViewApi {
 public:
  static constexpr std::size_t kMaxItemsPerPage = 1000;

  // Throws vla::Error (invalid argument) when `dir` is not a directory or holds no dataset,
  // saying which files were looked for.
  explicit ViewApi(std::filesystem::path dir);

  const std::vector<std::string>& kinds() const { return kinds_; }
  nlohmann::json dataset() const;
  nlohmann::json episodes() const;
  nlohmann::json episode(int index) const;
  Response episode_frame(int index, const std::string& camera, int t, bool jpeg) const;
  Response episode_audio(int index) const;
  nlohmann::json frames(const FrameFilter& filter) const;
  Response image(const std::string& name) const;
  nlohmann::json qa(const std::string& text, std::size_t offset, std::size_t limit) const;
  Router make_router() const;

  // An answer other than 200, thrown by the methods above and turned into {"error": message}.
  struct Failure {
    int status;
    std::string message;
  };

 private:
  // A file's identity for the caches: its size and modification time.
  struct Stamp {
    std::uintmax_t size = 0;
    std::int64_t mtime_ns = -1;
    friend bool operator==(const Stamp&, const Stamp&) = default;
  };
  const std::vector<data::EpisodeSummary>& summaries() const;  // holds mutex_
  std::shared_ptr<const data::Episode> load(int index) const;
  const std::vector<data::FrameRecord>& frame_records() const;  // holds mutex_
  const std::vector<data::QaRecord>& qa_records() const;        // holds mutex_
  void require(const char* kind) const;

  std::filesystem::path dir_;
  std::vector<std::string> kinds_;
  mutable std::mutex mutex_;
  mutable Stamp summaries_stamp_, frames_stamp_, qa_stamp_;
  mutable std::vector<data::EpisodeSummary> summaries_;
  mutable nlohmann::json env_args_;
  mutable std::vector<data::FrameRecord> frames_;
  mutable std::vector<data::QaRecord> qa_;
  mutable int cached_index_ = -1;
  mutable std::shared_ptr<const data::Episode> cached_;
};

// The viewer's HTTP server: ViewApi's router on HttpServer (page_server.h); api() is the
// ViewApi, for the dataset's kinds.
using ViewServer = PageServer<ViewApi>;

}  // namespace vla::serve
