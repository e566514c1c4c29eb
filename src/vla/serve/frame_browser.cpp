#include "vla/serve/frame_browser.h"

#include <algorithm>
#include <cctype>

#include "vla/serve/http_message.h"

namespace vla::serve {
namespace {

nlohmann::json parse_output(const data::FrameRecord& record) {
  return nlohmann::json::parse(record.output, nullptr, /*allow_exceptions=*/false);
}

}  // namespace

std::string frame_category(const data::FrameRecord& record) {
  const std::string& name = record.image_file_name;
  if (name.starts_with("rotate_left_")) return "rotate_left";
  if (name.starts_with("rotate_right_")) return "rotate_right";
  if (name.starts_with("no_")) return "no_target";
  if (name.starts_with("dagger_")) return "dagger";
  if (name.find("_from_") != std::string::npos) {
    const nlohmann::json out = parse_output(record);
    const nlohmann::json* distance = nullptr;
    if (out.is_object() && out.contains("params") && out["params"].is_object() &&
        out["params"].contains("distance")) {
      distance = &out["params"]["distance"];
    }
    if (distance && distance->is_number() && distance->get<double>() == 0.0) return "stop";
    return "move_forward";
  }
  return "other";
}

std::string frame_action(const data::FrameRecord& record) {
  const nlohmann::json out = parse_output(record);
  if (out.is_object() && out.contains("action") && out["action"].is_string()) {
    return out["action"].get<std::string>();
  }
  return "invalid";
}

nlohmann::json filter_frames(const std::vector<data::FrameRecord>& records,
                             const FrameFilter& filter) {
  std::map<std::string, std::size_t> categories, actions;
  nlohmann::json items = nlohmann::json::array();
  const std::string text = ascii_lower(filter.text);
  std::size_t count = 0;
  for (const data::FrameRecord& r : records) {
    const std::string category = frame_category(r);
    const std::string action = frame_action(r);
    ++categories[category];
    ++actions[action];
    if (!filter.category.empty() && category != filter.category) continue;
    if (!filter.action.empty() && action != filter.action) continue;
    if (!text.empty() && ascii_lower(r.instruction).find(text) == std::string::npos) continue;
    if (count >= filter.offset && items.size() < filter.limit) {
      items.push_back({{"name", r.image_file_name},
                       {"instruction", r.instruction},
                       {"output", r.output},
                       {"category", category},
                       {"action", action}});
    }
    ++count;
  }
  return {{"total", records.size()},  {"count", count},     {"offset", filter.offset},
          {"categories", categories}, {"actions", actions}, {"items", std::move(items)}};
}

}  // namespace vla::serve
