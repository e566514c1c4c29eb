#include "vla/serve/episode_view_json.h"

#include <algorithm>
#include <array>

#include "vla/core/error.h"
#include "vla/sim/registry.h"
#include "vla/sim/world.h"

namespace vla::serve {
namespace {

// The world's own names, or none when the dataset comes from a world this build lacks or the
// recorded width differs from what the world declares (an older recording).
std::vector<std::string> world_names(const nlohmann::json& env_args, const std::string& space) {
  if (!env_args.is_object() || !env_args.contains("env_name") ||
      !env_args["env_name"].is_string()) {
    return {};
  }
  try {
    const sim::World& world = sim::find_world(env_args["env_name"].get<std::string>());
    if (space == "state") return world.features().state;
    std::string interface;
    if (space == "actions" && env_args.contains("action_interface") &&
        env_args["action_interface"].is_string()) {
      interface = env_args["action_interface"].get<std::string>();
    } else if (space.starts_with("actions_")) {
      interface = space.substr(8);
    }
    if (interface.empty()) return {};
    return world.features().action(sim::parse_action_interface(interface)).names;
  } catch (const Error&) {
    return {};  // unknown world or interface: generic names
  }
}

nlohmann::json series(const nlohmann::json& env_args, const std::string& space,
                      const std::vector<std::vector<double>>& rows) {
  const std::size_t dims = rows.empty() ? 0 : rows.front().size();
  return {{"names", dimension_names(env_args, space, dims)}, {"values", rows}};
}

nlohmann::json parsed_or_text(const std::string& text) {
  if (text.empty()) return nullptr;
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  return j.is_discarded() ? nlohmann::json(text) : j;
}

nlohmann::json camera_json(const std::string& name, const std::vector<Image>& frames) {
  const Image& first = frames.front();
  return {{"name", name}, {"width", first.width}, {"height", first.height}};
}

}  // namespace

std::vector<std::string> dimension_names(const nlohmann::json& env_args, const std::string& space,
                                         std::size_t dims) {
  std::vector<std::string> names = world_names(env_args, space);
  if (names.size() == dims) return names;
  names.clear();
  for (std::size_t i = 0; i < dims; ++i) names.push_back(space + "[" + std::to_string(i) + "]");
  return names;
}

std::vector<std::array<float, 2>> waveform_peaks(const std::vector<float>& samples, int buckets) {
  std::vector<std::array<float, 2>> peaks;
  if (samples.empty() || buckets <= 0) return peaks;
  const std::size_t n = std::min(samples.size(), static_cast<std::size_t>(buckets));
  peaks.reserve(n);
  for (std::size_t b = 0; b < n; ++b) {
    const std::size_t from = b * samples.size() / n;
    const std::size_t to = std::max(from + 1, (b + 1) * samples.size() / n);
    const auto [lo, hi] = std::minmax_element(samples.begin() + static_cast<std::ptrdiff_t>(from),
                                              samples.begin() + static_cast<std::ptrdiff_t>(to));
    peaks.push_back({*lo, *hi});
  }
  return peaks;
}

nlohmann::json episode_view_json(const data::Episode& e, int index,
                                 const nlohmann::json& env_args) {
  nlohmann::json cameras = nlohmann::json::array();
  if (!e.front.empty()) cameras.push_back(camera_json("front", e.front));
  for (const auto& [name, frames] : e.cameras) {
    if (!frames.empty()) cameras.push_back(camera_json(name, frames));
  }
  nlohmann::json depth = nullptr;
  if (!e.depth_mm.empty() && !e.front.empty()) {
    depth = {{"name", "front_depth"}, {"width", e.front[0].width}, {"height", e.front[0].height}};
  }
  nlohmann::json extra = nlohmann::json::object();
  for (const auto& [name, rows] : e.extra_actions) extra[name] = series(env_args, name, rows);
  nlohmann::json audio = nullptr;
  if (!e.audio.empty()) {
    nlohmann::json peaks = nlohmann::json::array();
    for (const auto& p : waveform_peaks(e.audio, kWaveformBuckets)) peaks.push_back({p[0], p[1]});
    audio = {{"sample_rate_hz", e.audio_sample_rate_hz},
             {"samples", e.audio.size()},
             {"duration_s", static_cast<double>(e.audio.size()) / e.audio_sample_rate_hz},
             {"peaks", std::move(peaks)}};
  }
  return {
      {"index", index},
      {"instruction", e.instruction},
      {"target", e.target},
      {"seed", std::to_string(e.seed)},  // text: JS numbers hold 53 bits exactly, seeds have 64
      {"success", e.success},
      {"action_interface", e.action_interface},
      {"length", e.num_samples()},
      {"cameras", std::move(cameras)},
      {"depth", std::move(depth)},
      {"state", series(env_args, "state", e.states)},
      {"actions", series(env_args, "actions", e.actions)},
      {"extra_actions", std::move(extra)},
      {"rewards", e.rewards},
      {"dones", e.dones},
      {"timestamps", e.timestamps.empty() ? nlohmann::json(nullptr) : nlohmann::json(e.timestamps)},
      {"action_texts", e.action_texts},
      {"audio", std::move(audio)},
      {"annotations", parsed_or_text(e.annotations)},
      {"metadata", parsed_or_text(e.metadata)}};
}

}  // namespace vla::serve
