#include "vla/serve/view_api.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

#include "vla/audio/wav.h"
#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/serve/depth_colour.h"
#include "vla/serve/episode_view_json.h"
#include "vla/serve/http_message.h"
#include "vla/serve/web_routes.h"

namespace vla::serve {

namespace fs = std::filesystem;

namespace {

constexpr const char* kDepthCamera = "front_depth";

[[noreturn]] void fail(int status, const std::string& message) {
  throw ViewApi::Failure{status, message};
}

// A non-negative integer query parameter; `fallback` when absent (-1: required).
std::int64_t int_param(const Request& request, const char* name, std::int64_t fallback) {
  const auto it = request.query.find(name);
  if (it == request.query.end() || it->second.empty()) {
    if (fallback < 0) fail(400, std::string("missing ?") + name + "=N");
    return fallback;
  }
  std::int64_t value = 0;
  const char* end = it->second.data() + it->second.size();
  const auto [ptr, ec] = std::from_chars(it->second.data(), end, value);
  if (ec != std::errc() || ptr != end || value < 0) {
    fail(400, std::string(name) + "='" + it->second + "' is not a non-negative integer");
  }
  return value;
}

std::string text_param(const Request& request, const char* name) {
  const auto it = request.query.find(name);
  return it == request.query.end() ? std::string() : it->second;
}

// Runs a handler, turning Failure into its status and a file error (the dataset's own files,
// which the person running the viewer owns) into 422 with the message naming the file.
Handler guarded(std::function<Response(const Request&)> body) {
  return [body = std::move(body)](const Request& request) {
    try {
      return body(request);
    } catch (const ViewApi::Failure& f) {
      return error_response(f.status, f.message);
    } catch (const Error& e) {
      if (e.category() == ErrorCategory::kInvalidArgument) return error_response(400, e.what());
      if (e.category() == ErrorCategory::kInternal) throw;  // a bug: the router's generic 500
      return error_response(422, e.what());
    }
  };
}

Response bytes_response(std::string body, const std::string& content_type) {
  Response res;
  res.content_type = content_type;
  res.body = std::move(body);
  res.headers["Cache-Control"] = "no-cache";
  return res;
}

// Refuses names that could leave DIR/images: only plain file names are served.
void check_image_name(const std::string& name) {
  const auto refuse = [&name](const char* why) {
    fail(400, "image name '" + name + "' refused: " + why);
  };
  if (name.empty()) refuse("empty");
  if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos)
    refuse("not a plain file name");
  if (name == "." || name == "..") refuse("path traversal");
  if (name.find('\0') != std::string::npos) refuse("NUL byte");
}

std::string image_type(const std::string& name) {
  std::string ext = fs::path(name).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  return "";
}

nlohmann::json summary_json(const data::EpisodeSummary& s) {
  nlohmann::json j = {
      {"index", s.index},
      {"instruction", s.instruction},
      {"target", s.target},
      {"action_interface", s.action_interface},
      {"seed",
       std::to_string(s.seed)},  // text: a uint64 seed can exceed what JS numbers hold exactly
      {"success", s.success},
      {"length", s.length},
      {"cameras", s.cameras},
      {"depth", s.has_depth},
      {"audio_samples", s.audio_samples},
      {"annotations", s.has_annotations},
      {"metadata", s.has_metadata}};
  if (!s.error.empty()) j["error"] = s.error;
  return j;
}

}  // namespace

std::vector<std::string> dataset_kinds(const fs::path& dir) {
  std::vector<std::string> kinds;
  std::error_code ec;
  if (fs::is_regular_file(dir / data::kEpisodeIndexName, ec)) kinds.push_back("episodes");
  if (fs::is_regular_file(dir / data::kFrameCsvName, ec)) kinds.push_back("frames");
  if (fs::is_regular_file(dir / data::kQaCsvName, ec)) kinds.push_back("qa");
  return kinds;
}

ViewApi::ViewApi(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) {
    throw_invalid_argument("'" + dir_.string() + "' is not a directory");
  }
  kinds_ = dataset_kinds(dir_);
  if (kinds_.empty()) {
    throw_invalid_argument("'" + dir_.string() +
                           "' is not a dataset: it holds no episodes.hdf5 (an episode dataset), "
                           "no labels.csv (a frame set: labels.csv + images/) and no qa.csv (a "
                           "scene QA set)");
  }
}

void ViewApi::require(const char* kind) const {
  if (std::find(kinds_.begin(), kinds_.end(), kind) == kinds_.end()) {
    fail(
        404, "'" + dir_.string() + "' holds no " + kind + " (it holds: " + [this] {
          std::string s;
          for (const auto& k : kinds_) s += (s.empty() ? "" : ", ") + k;
          return s;
        }() + ")");
  }
}

namespace {
// Size + modification time, or the default when the file is gone (which then reads as changed
// and fails with the reader's own message naming it).
template <typename Stamp>
Stamp stamp_of(const fs::path& file) {
  std::error_code ec;
  Stamp s;
  s.size = fs::file_size(file, ec);
  if (ec) return Stamp{};
  const auto t = fs::last_write_time(file, ec);
  s.mtime_ns = ec ? -1 : static_cast<std::int64_t>(t.time_since_epoch().count());
  return s;
}
}  // namespace

const std::vector<data::EpisodeSummary>& ViewApi::summaries() const {
  const fs::path index = dir_ / data::kEpisodeIndexName;
  const Stamp now = stamp_of<Stamp>(index);
  if (now.mtime_ns >= 0 && now == summaries_stamp_) return summaries_;
  summaries_ = data::read_episode_summaries(dir_);
  env_args_ = data::EpisodeReader(dir_).env_args();
  summaries_stamp_ = now;
  cached_index_ = -1;  // a rewritten index may point at other files
  cached_.reset();
  return summaries_;
}

std::shared_ptr<const data::Episode> ViewApi::load(int index) const {
  require("episodes");
  std::lock_guard lock(mutex_);
  const auto& list = summaries();
  if (index < 0 || index >= static_cast<int>(list.size())) {
    fail(404, "no episode " + std::to_string(index) + ": the dataset has " +
                  std::to_string(list.size()) + " episodes (index 0 to " +
                  std::to_string(static_cast<int>(list.size()) - 1) + ")");
  }
  if (cached_ && cached_index_ == index) return cached_;
  const fs::path file = dir_ / data::kEpisodeDirName / ("demo_" + std::to_string(index) + ".hdf5");
  try {
    data::quiet_hdf5_errors_on_this_thread();
    cached_ = std::make_shared<const data::Episode>(data::EpisodeReader(dir_).read(index));
  } catch (const Error& e) {
    std::error_code ec;
    const std::string missing = fs::exists(file, ec) ? "" : " (the file is missing)";
    fail(422, "episode " + std::to_string(index) + " ('" + file.string() + "'" + missing +
                  ") cannot be read: " + e.what());
  }
  cached_index_ = index;
  return cached_;
}

nlohmann::json ViewApi::episodes() const {
  require("episodes");
  std::lock_guard lock(mutex_);
  nlohmann::json list = nlohmann::json::array();
  for (const auto& s : summaries()) list.push_back(summary_json(s));
  return {{"count", list.size()}, {"env_args", env_args_}, {"episodes", std::move(list)}};
}

nlohmann::json ViewApi::episode(int index) const {
  const auto e = load(index);
  std::lock_guard lock(mutex_);
  return episode_view_json(*e, index, env_args_);
}

Response ViewApi::episode_frame(int index, const std::string& camera, int t, bool jpeg) const {
  const auto e = load(index);
  const int steps = static_cast<int>(e->num_samples());
  if (t < 0 || t >= steps) {
    fail(400, "t=" + std::to_string(t) + " out of range: episode " + std::to_string(index) +
                  " has " + std::to_string(steps) + " steps (t = 0 to " +
                  std::to_string(steps - 1) + ")");
  }
  Image picture;
  Response res;
  if (camera == kDepthCamera && !e->depth_mm.empty()) {
    const Image& size = e->front.at(static_cast<std::size_t>(t));
    ColouredDepth d =
        colour_map_depth(e->depth_mm[static_cast<std::size_t>(t)], size.width, size.height);
    picture = std::move(d.image);
    res.headers["X-Depth-Min-Mm"] = std::to_string(d.min_mm);
    res.headers["X-Depth-Max-Mm"] = std::to_string(d.max_mm);
  } else if (camera == "front" && !e->front.empty()) {
    picture = e->front[static_cast<std::size_t>(t)];
  } else if (auto it = e->cameras.find(camera); it != e->cameras.end() && !it->second.empty()) {
    picture = it->second[static_cast<std::size_t>(t)];
  } else {
    std::string names = e->front.empty() ? "" : "front";
    for (const auto& [name, frames] : e->cameras) names += (names.empty() ? "" : ", ") + name;
    if (!e->depth_mm.empty()) names += std::string(names.empty() ? "" : ", ") + kDepthCamera;
    fail(404, "episode " + std::to_string(index) + " has no camera '" + camera +
                  "' (it has: " + (names.empty() ? "none" : names) + ")");
  }
  res.content_type = jpeg ? "image/jpeg" : "image/png";
  res.body = jpeg ? encode_jpeg(picture) : encode_png(picture);
  res.headers["Cache-Control"] = "no-cache";
  return res;
}

Response ViewApi::episode_audio(int index) const {
  const auto e = load(index);
  if (e->audio.empty()) fail(404, "episode " + std::to_string(index) + " has no sound");
  AudioClip clip;
  clip.sample_rate_hz = e->audio_sample_rate_hz;
  clip.samples = e->audio;
  return bytes_response(audio::encode_wav(clip), "audio/wav");
}

const std::vector<data::FrameRecord>& ViewApi::frame_records() const {
  const fs::path csv = dir_ / data::kFrameCsvName;
  const Stamp now = stamp_of<Stamp>(csv);
  if (now.mtime_ns >= 0 && now == frames_stamp_) return frames_;
  frames_ = data::read_frame_csv(csv);
  frames_stamp_ = now;
  return frames_;
}

const std::vector<data::QaRecord>& ViewApi::qa_records() const {
  const fs::path csv = dir_ / data::kQaCsvName;
  const Stamp now = stamp_of<Stamp>(csv);
  if (now.mtime_ns >= 0 && now == qa_stamp_) return qa_;
  qa_ = data::read_qa_csv(csv);
  qa_stamp_ = now;
  return qa_;
}

nlohmann::json ViewApi::frames(const FrameFilter& filter) const {
  require("frames");
  std::lock_guard lock(mutex_);
  return filter_frames(frame_records(), filter);
}

nlohmann::json ViewApi::qa(const std::string& text, std::size_t offset, std::size_t limit) const {
  require("qa");
  std::lock_guard lock(mutex_);
  const std::string needle = ascii_lower(text);
  nlohmann::json items = nlohmann::json::array();
  std::size_t count = 0;
  for (const data::QaRecord& r : qa_records()) {
    if (!needle.empty() && ascii_lower(r.question).find(needle) == std::string::npos &&
        ascii_lower(r.answer).find(needle) == std::string::npos) {
      continue;
    }
    if (count >= offset && items.size() < limit) {
      items.push_back(
          {{"name", r.image_file_name}, {"question", r.question}, {"answer", r.answer}});
    }
    ++count;
  }
  return {{"total", qa_.size()}, {"count", count}, {"offset", offset}, {"items", std::move(items)}};
}

Response ViewApi::image(const std::string& name) const {
  check_image_name(name);
  const std::string type = image_type(name);
  if (type.empty()) fail(400, "image name '" + name + "' refused: not a .png or .jpg file");
  const fs::path file = dir_ / data::kFrameImageDir / name;
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(404, "no image '" + name + "': cannot read '" + file.string() + "'");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes_response(std::move(bytes).str(), type);
}

nlohmann::json ViewApi::dataset() const {
  nlohmann::json j = {{"dir", dir_.string()}, {"kinds", kinds_}};
  const auto count = [&](const char* kind, auto read) -> nlohmann::json {
    if (std::find(kinds_.begin(), kinds_.end(), kind) == kinds_.end()) return nullptr;
    try {
      std::lock_guard lock(mutex_);
      return {{"count", read()}};
    } catch (const Error& e) {
      return {{"count", 0}, {"error", e.what()}};  // the page says why; the others still show
    }
  };
  j["episodes"] = count("episodes", [this] { return summaries().size(); });
  {
    std::lock_guard lock(mutex_);
    j["env_args"] = env_args_;
  }
  j["frames"] = count("frames", [this] { return frame_records().size(); });
  j["qa"] = count("qa", [this] { return qa_records().size(); });
  return j;
}

Router ViewApi::make_router() const {
  Router r;
  add_web_asset_routes(r, "/view.html");
  r.add({"GET", "/healthz",
         [](const Request&) {
           return json_value_response({{"status", "ok"}});
         },
         false, false});
  r.add({"GET", "/v1/dataset",
         guarded([this](const Request&) { return json_value_response(dataset()); }), true, true});
  r.add({"GET", "/v1/episodes",
         guarded([this](const Request&) { return json_value_response(episodes()); }), true, true});
  r.add({"GET", "/v1/episode", guarded([this](const Request& q) {
           return json_value_response(episode(static_cast<int>(int_param(q, "index", -1))));
         }),
         true, true});
  r.add({"GET", "/v1/episode/frame", guarded([this](const Request& q) {
           const std::string camera = text_param(q, "camera");
           if (camera.empty()) fail(400, "missing ?camera=NAME");
           const std::string format = text_param(q, "format");
           if (!format.empty() && format != "png" && format != "jpeg")
             fail(400, "format='" + format + "': use png or jpeg");
           return episode_frame(static_cast<int>(int_param(q, "index", -1)), camera,
                                static_cast<int>(int_param(q, "t", -1)), format == "jpeg");
         }),
         true, true});
  r.add({"GET", "/v1/episode/audio.wav", guarded([this](const Request& q) {
           return episode_audio(static_cast<int>(int_param(q, "index", -1)));
         }),
         true, true});
  r.add({"GET", "/v1/frames", guarded([this](const Request& q) {
           FrameFilter f;
           f.category = text_param(q, "category");
           f.action = text_param(q, "action");
           f.text = text_param(q, "q");
           f.offset = static_cast<std::size_t>(int_param(q, "offset", 0));
           f.limit = std::min<std::size_t>(kMaxItemsPerPage,
                                           static_cast<std::size_t>(int_param(q, "limit", 200)));
           return json_value_response(frames(f));
         }),
         true, true});
  r.add({"GET", "/v1/frames/image",
         guarded([this](const Request& q) { return image(text_param(q, "name")); }), true, true});
  r.add({"GET", "/v1/qa", guarded([this](const Request& q) {
           const auto limit = std::min<std::size_t>(
               kMaxItemsPerPage, static_cast<std::size_t>(int_param(q, "limit", 200)));
           return json_value_response(
               qa(text_param(q, "q"), static_cast<std::size_t>(int_param(q, "offset", 0)), limit));
         }),
         true, true});
  return r;
}

}  // namespace vla::serve
