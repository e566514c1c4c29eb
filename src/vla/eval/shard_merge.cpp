#include "vla/eval/shard_merge.h"

#include <algorithm>
#include <map>
#include <string>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/eval/report.h"

namespace vla::eval {
namespace {

template <class T>
T field(const nlohmann::json& j, const char* name) {
  if (!j.contains(name)) throw_bad_config(std::string("closed-loop shard: missing '") + name + "'");
  try {
    return j.at(name).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw_bad_config(std::string("closed-loop shard: '") + name + "' has the wrong type");
  }
}

EpisodeResult episode_from_json(const nlohmann::json& j) {
  EpisodeResult e;
  e.target = field<std::string>(j, "target");
  e.instruction = field<std::string>(j, "instruction");
  e.paraphrases = field<std::string>(j, "paraphrases");
  e.layout = field<std::string>(j, "layout");
  e.room = field<std::string>(j, "room");
  e.seed = field<std::uint64_t>(j, "seed");
  e.success = field<bool>(j, "success");
  e.stopped = field<bool>(j, "stopped");
  e.truncated = field<bool>(j, "truncated");
  e.wrong_target_name = field<std::string>(j, "wrong_target");
  e.wrong_target = !e.wrong_target_name.empty();
  e.steps = field<int>(j, "steps");
  e.collisions = field<int>(j, "collisions");
  e.rejected = field<int>(j, "rejected_actions");
  e.final_distance_m = field<double>(j, "final_distance_m");
  e.final_bearing_deg = field<double>(j, "final_bearing_deg");
  return e;
}

std::filesystem::path shard_file(const std::filesystem::path& dir, int k) {
  return dir / ("shard_" + std::to_string(k) + ".json");
}
std::filesystem::path frame_file(const std::filesystem::path& dir, int k, std::size_t i) {
  return dir / ("shard_" + std::to_string(k) + "_gif_" + std::to_string(i) + ".png");
}

}  // namespace

nlohmann::json shard_json(const ClosedLoopResult& shard) {
  nlohmann::json episodes = nlohmann::json::array();
  for (const auto& e : shard.episodes) episodes.push_back(episode_json(e));
  return {{"interface", shard.interface},
          {"episodes", episodes},
          {"episode_index", shard.episode_index},
          {"gif_frame_episode", shard.gif_frame_episode},
          {"gif_frames", shard.gif_frames.size()}};
}

ClosedLoopResult shard_from_json(const nlohmann::json& j) {
  ClosedLoopResult r;
  r.interface = field<std::string>(j, "interface");
  for (const auto& e : field<nlohmann::json>(j, "episodes")) {
    r.episodes.push_back(episode_from_json(e));
  }
  r.episode_index = field<std::vector<int>>(j, "episode_index");
  r.gif_frame_episode = field<std::vector<int>>(j, "gif_frame_episode");
  if (r.episode_index.size() != r.episodes.size()) {
    throw_bad_config("closed-loop shard: episode_index does not match the episodes");
  }
  return r;
}

void write_shard(const std::filesystem::path& dir, int k, const ClosedLoopResult& shard) {
  for (std::size_t i = 0; i < shard.gif_frames.size(); ++i) {
    write_png(frame_file(dir, k, i), shard.gif_frames[i]);
  }
  // The JSON last: its presence says the shard is complete.
  write_file_atomic(shard_file(dir, k), shard_json(shard).dump());
}

ClosedLoopResult read_shard(const std::filesystem::path& dir, int k) {
  const nlohmann::json j = nlohmann::json::parse(read_file(shard_file(dir, k)), nullptr, false);
  if (j.is_discarded()) throw_bad_config("closed-loop shard " + std::to_string(k) + ": not JSON");
  ClosedLoopResult r = shard_from_json(j);
  const auto frames = field<std::size_t>(j, "gif_frames");
  if (frames != r.gif_frame_episode.size()) {
    throw_bad_config("closed-loop shard: gif_frames does not match gif_frame_episode");
  }
  for (std::size_t i = 0; i < frames; ++i) r.gif_frames.push_back(read_png(frame_file(dir, k, i)));
  return r;
}

ClosedLoopResult merge_shards(const ClosedLoopConfig& config,
                              std::vector<ClosedLoopResult> shards) {
  ClosedLoopResult out;
  out.config = config.resolved();
  out.config.shard = {};
  std::map<int, EpisodeResult> episodes;
  std::map<int, std::vector<Image>> frames;  // per plan index, in the order recorded
  for (auto& s : shards) {
    if (out.interface.empty()) out.interface = s.interface;
    if (s.interface != out.interface) {
      throw Error(ErrorCategory::kInternal, "closed-loop shards disagree on the interface");
    }
    for (std::size_t i = 0; i < s.episodes.size(); ++i) {
      if (!episodes.emplace(s.episode_index[i], std::move(s.episodes[i])).second) {
        throw Error(ErrorCategory::kInternal,
                    "closed-loop shards: episode " + std::to_string(s.episode_index[i]) + " twice");
      }
    }
    for (std::size_t i = 0; i < s.gif_frames.size(); ++i) {
      frames[s.gif_frame_episode[i]].push_back(std::move(s.gif_frames[i]));
    }
  }
  for (const auto& [index, e] : episodes) {
    if (index != static_cast<int>(out.episodes.size())) {
      throw Error(ErrorCategory::kInternal, "closed-loop shards: episode " +
                                                std::to_string(out.episodes.size()) + " missing");
    }
    out.episodes.push_back(e);
    out.episode_index.push_back(index);
  }
  // The serial run keeps only frames of the first frame's size (one GIF, one size).
  for (auto& [index, list] : frames) {
    for (auto& f : list) {
      if (!out.gif_frames.empty() &&
          (f.width != out.gif_frames[0].width || f.height != out.gif_frames[0].height)) {
        continue;
      }
      out.gif_frames.push_back(std::move(f));
      out.gif_frame_episode.push_back(index);
    }
  }
  out.groups = report_groups(out.config, out.episodes);
  return out;
}

}  // namespace vla::eval
