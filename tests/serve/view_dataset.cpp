#include "view_dataset.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "vla/data/qa_dataset.h"

namespace vla::serve::testing {
namespace {

// A picture that differs in every step and camera: a gradient with a square that moves with t.
Image camera_frame(int t, int camera) {
  Image im(kViewWidth, kViewHeight, 3);
  for (int y = 0; y < kViewHeight; ++y) {
    for (int x = 0; x < kViewWidth; ++x) {
      const bool square = x >= t && x < t + 12 && y >= 18 && y < 30;
      im.at(x, y, 0) = static_cast<std::uint8_t>(square ? 240 : (x * 4 + camera * 90) % 256);
      im.at(x, y, 1) = static_cast<std::uint8_t>(square ? 200 - camera * 150 : y * 5);
      im.at(x, y, 2) = static_cast<std::uint8_t>((t * 6 + camera * 60) % 256);
    }
  }
  return im;
}

std::vector<std::uint16_t> depth_frame(int t) {
  std::vector<std::uint16_t> mm(kViewWidth * kViewHeight);
  for (int y = 0; y < kViewHeight; ++y) {
    for (int x = 0; x < kViewWidth; ++x) {
      // No reading in the top-left corner; otherwise farther to the right and down the frame.
      mm[y * kViewWidth + x] =
          (x < 4 && y < 4) ? 0 : static_cast<std::uint16_t>(500 + 40 * x + 10 * y + 5 * t);
    }
  }
  return mm;
}

}  // namespace

data::Episode view_episode(int index) {
  data::Episode e;
  const int steps = index == 0 ? 40 : 25;
  e.instruction = index == 0 ? "ring the bell then find the ball" : "find the medical kit";
  e.seed = index == 0 ? 1234 : 99;
  e.success = index == 0;
  e.target = index == 0 ? "ball" : "medkit";
  e.action_interface = "twist";
  for (int t = 0; t < steps; ++t) {
    e.front.push_back(camera_frame(t, 0));
    e.states.push_back({0.1 * t, -0.05 * t, 0.02 * t, 0.3 + 0.01 * t, std::sin(0.3 * t)});
    e.actions.push_back({0.5 - 0.01 * t, 0.2 * std::cos(0.2 * t) + index});
    e.rewards.push_back(index == 0 && t == steps - 1 ? 1.0 : 0.0);
    e.dones.push_back(t == steps - 1 ? 1 : 0);
  }
  if (index != 0) return e;
  for (int t = 0; t < steps; ++t) {
    e.cameras["overhead"].push_back(camera_frame(t, 1));
    e.depth_mm.push_back(depth_frame(t));
    e.timestamps.push_back(0.1 * t);
    e.extra_actions["actions_joint_delta"].push_back({0.01 * t, -0.01 * t});
  }
  const int samples = kViewAudioRateHz * 3 / 4;  // 0.75 s: a decaying 440 Hz bell
  for (int i = 0; i < samples; ++i) {
    const double s = static_cast<double>(i) / kViewAudioRateHz;
    e.audio.push_back(static_cast<float>(0.8 * std::exp(-4.0 * s) * std::sin(2 * M_PI * 440 * s)));
  }
  e.audio_sample_rate_hz = kViewAudioRateHz;
  e.annotations = nlohmann::json{{"caption", "a robot rings a bell and drives to the ball"},
                                 {"qa", {{{"q", "what rang?"}, {"a", "the bell"}}}},
                                 {"rewrites", {"go to the ball after the bell", "bell, then ball"}},
                                 {"context", "the bell is on the left"}}
                      .dump();
  e.metadata = R"({"policy": "scripted expert", "interventions": 0})";
  return e;
}

std::vector<data::FrameRecord> view_frame_records() {
  const std::string move = R"({"action": "move", "params": {"distance": 1.5}})";
  const std::string stop = R"({"action": "move", "params": {"distance": 0.0}})";
  const std::string left =
      R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": false}})";
  const std::string right =
      R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": true}})";
  return {
      {"1.50_from_ball_1.png", "go to the ball", move},
      {"2.10_from_medkit_1.png", "find the medical kit", move},
      {"0.35_from_ball_2.png", "go to the ball", stop},
      {"rotate_left_ball_1.png", "go to the ball", left},
      {"no_trash_bin_1.png", "head for the trash bin", left},
      {"1.20_from_trash_bin_1.png", "head for the trash bin", move},
      {"0.30_from_medkit_2.png", "find the medical kit", stop},
      {"rotate_right_medkit_1.png", "find the medical kit", right},
      {"rotate_left_trash_bin_1.png", "head for the trash bin", left},
      {"no_ball_1.png", "go to the ball", left},
  };
}

Image view_frame_image(int i) {
  Image im(32, 24, 3);
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      im.at(x, y, 0) = static_cast<std::uint8_t>(i * 25);
      im.at(x, y, 1) = static_cast<std::uint8_t>(x * 8);
      im.at(x, y, 2) = static_cast<std::uint8_t>(y * 10);
    }
  }
  return im;
}

void write_view_dataset(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / data::kFrameImageDir);
  {
    const nlohmann::json env_args = {{"env_name", "nav"},
                                     {"action_interface", "twist"},
                                     {"seed", 7},
                                     {"targets", {"ball", "medkit"}},
                                     {"env_kwargs", {{"image_width", kViewWidth}}}};
    data::EpisodeWriter writer(dir, env_args);
    writer.append(view_episode(0));
    writer.append(view_episode(1));
  }
  const auto records = view_frame_records();
  for (std::size_t i = 0; i < records.size(); ++i) {
    write_png(dir / data::kFrameImageDir / records[i].image_file_name,
              view_frame_image(static_cast<int>(i)));
  }
  data::write_frame_csv(dir / data::kFrameCsvName, records);
  write_png(dir / data::kQaImageDir / "qa_000000.png", view_frame_image(0));
  data::write_qa_csv(dir / data::kQaCsvName,
                     {{"qa_000000.png", "Is there a soccer ball?", "yes"},
                      {"qa_000000.png", "How far away is the soccer ball?", "about 1.5 metres"},
                      {"qa_000000.png", "What colour is the soccer ball?", "black and white"}});
}

}  // namespace vla::serve::testing
