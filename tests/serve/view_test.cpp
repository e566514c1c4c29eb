// `vla view`'s endpoints (src/vla/serve/view_api.h) over a real ViewServer on port 0, driven by
// the suite's Beast client, on a dataset the test writes itself (view_dataset.h: two episodes
// with two cameras, depth, sound and annotations in the first; a frame set; a QA set): the
// episode list, every array as written, frames decoded back to the written pixels, the WAV,
// the frame filter, and bad input / bad files answered 4xx with a message naming them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_client.h"
#include "tests/support/temp_dir.h"
#include "view_dataset.h"
#include "vla/audio/wav.h"
#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/serve/depth_colour.h"
#include "vla/serve/view_api.h"

namespace vla::serve {
namespace {

namespace fs = std::filesystem;
using testing::http_request;

nlohmann::json get_json(int port, const std::string& target, int expect_status = 200) {
  const auto res = http_request(port, "GET", target);
  EXPECT_EQ(res.status, expect_status) << target << ": " << res.body;
  return nlohmann::json::parse(res.body);
}

// The error message of a refused request, after checking its status.
std::string error_of(int port, const std::string& target, int expect_status) {
  const auto res = http_request(port, "GET", target);
  EXPECT_EQ(res.status, expect_status) << target << ": " << res.body;
  const auto j = nlohmann::json::parse(res.body, nullptr, false);
  return j.is_object() && j.contains("error") ? j["error"].get<std::string>() : res.body;
}

std::string test_name() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

class ViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = vla::testing::fresh_path("view/" + test_name());
    testing::write_view_dataset(dir_);
    start();
  }
  void start() {
    ServerConfig config;
    config.port = 0;
    server_ = std::make_unique<ViewServer>(config, dir_);
    server_->start();
    port_ = server_->port();
  }
  void TearDown() override {
    if (server_) server_->stop();
  }

  fs::path dir_;
  std::unique_ptr<ViewServer> server_;
  int port_ = 0;
};

TEST_F(ViewTest, DatasetSaysWhichKindsTheFolderHolds) {
  const nlohmann::json d = get_json(port_, "/v1/dataset");
  EXPECT_EQ(d["kinds"], nlohmann::json({"episodes", "frames", "qa"}));
  EXPECT_EQ(d["episodes"]["count"], 2);
  EXPECT_EQ(d["frames"]["count"], 10);
  EXPECT_EQ(d["qa"]["count"], 3);
  EXPECT_EQ(d["env_args"]["env_name"], "nav");
}

TEST_F(ViewTest, ListsEpisodesWithInstructionLengthOutcomeSeedAndTarget) {
  const nlohmann::json body = get_json(port_, "/v1/episodes");
  ASSERT_EQ(body["count"], 2) << body.dump();
  const auto& list = body["episodes"];
  for (int i = 0; i < 2; ++i) {
    const data::Episode e = testing::view_episode(i);
    const auto& s = list[i];
    EXPECT_EQ(s["index"], i);
    EXPECT_EQ(s["instruction"], e.instruction);
    EXPECT_EQ(s["length"], e.num_samples());
    EXPECT_EQ(s["success"], e.success);
    EXPECT_EQ(s["seed"], std::to_string(e.seed));  // a string: uint64 > 2^53 stays exact in JS
    EXPECT_EQ(s["target"], e.target);
    EXPECT_EQ(s["audio_samples"], e.audio.size());
    EXPECT_EQ(s["depth"], !e.depth_mm.empty());
    EXPECT_EQ(s["annotations"], !e.annotations.empty());
    EXPECT_FALSE(s.contains("error"));
  }
  EXPECT_EQ(list[0]["cameras"], nlohmann::json({"front", "overhead"}));
  EXPECT_EQ(list[1]["cameras"], nlohmann::json({"front"}));
}

TEST_F(ViewTest, EpisodeArraysEqualWhatWasWrittenWithTheWorldsNames) {
  const data::Episode e = testing::view_episode(0);
  const nlohmann::json j = get_json(port_, "/v1/episode?index=0");
  EXPECT_EQ(j["length"], 40);
  EXPECT_EQ(j["seed"], "1234");
  EXPECT_EQ(j["state"]["values"].get<std::vector<std::vector<double>>>(), e.states);
  EXPECT_EQ(j["actions"]["values"].get<std::vector<std::vector<double>>>(), e.actions);
  // env_args names the nav world with twists: its own names, not generic ones.
  EXPECT_EQ(j["state"]["names"], nlohmann::json({"x", "y", "yaw", "v", "omega"}));
  EXPECT_EQ(j["actions"]["names"], nlohmann::json({"v", "omega"}));
  // nav takes no joint deltas: generic names, the values as written.
  const auto& extra = j["extra_actions"]["actions_joint_delta"];
  EXPECT_EQ(extra["names"], nlohmann::json({"actions_joint_delta[0]", "actions_joint_delta[1]"}));
  EXPECT_EQ(extra["values"].get<std::vector<std::vector<double>>>(),
            e.extra_actions.at("actions_joint_delta"));
  EXPECT_EQ(j["rewards"].get<std::vector<double>>(), e.rewards);
  EXPECT_EQ(j["dones"].get<std::vector<int>>().back(), 1);
  EXPECT_EQ(j["timestamps"].get<std::vector<double>>(), e.timestamps);
  ASSERT_EQ(j["cameras"].size(), 2u);
  EXPECT_EQ(j["cameras"][1], nlohmann::json({{"name", "overhead"}, {"width", 64}, {"height", 48}}));
  EXPECT_EQ(j["depth"]["name"], "front_depth");
  EXPECT_EQ(j["audio"]["samples"], e.audio.size());
  EXPECT_EQ(j["audio"]["sample_rate_hz"], 16000);
  EXPECT_EQ(j["audio"]["peaks"].size(), 800u);
  EXPECT_NEAR(j["audio"]["peaks"][0][1].get<double>(), 0.8, 0.05);  // the bell's first swing
  EXPECT_EQ(j["annotations"]["caption"], "a robot rings a bell and drives to the ball");
  EXPECT_EQ(j["annotations"]["rewrites"].size(), 2u);
  EXPECT_EQ(j["metadata"]["policy"], "scripted expert");

  const nlohmann::json quiet = get_json(port_, "/v1/episode?index=1");
  EXPECT_EQ(quiet["length"], 25);
  EXPECT_TRUE(quiet["audio"].is_null());
  EXPECT_TRUE(quiet["depth"].is_null());
  EXPECT_TRUE(quiet["timestamps"].is_null());
  EXPECT_TRUE(quiet["annotations"].is_null());
  EXPECT_EQ(quiet["actions"]["values"].get<std::vector<std::vector<double>>>(),
            testing::view_episode(1).actions);
}

TEST_F(ViewTest, FrameEndpointReturnsTheWrittenPixels) {
  const data::Episode e = testing::view_episode(0);
  for (int t : {0, 17, 39}) {
    const auto front =
        http_request(port_, "GET", "/v1/episode/frame?index=0&camera=front&t=" + std::to_string(t));
    ASSERT_EQ(front.status, 200) << front.body;
    EXPECT_EQ(front.headers.at("content-type"), "image/png");
    EXPECT_EQ(decode_png(front.body), e.front[t]) << "front, t = " << t;
    const auto overhead = http_request(
        port_, "GET", "/v1/episode/frame?index=0&camera=overhead&t=" + std::to_string(t));
    ASSERT_EQ(overhead.status, 200) << overhead.body;
    EXPECT_EQ(decode_png(overhead.body), e.cameras.at("overhead")[t]) << "overhead, t = " << t;
  }
  EXPECT_NE(e.front[0], e.front[17]);  // the comparison above could tell the steps apart
  const auto jpeg =
      http_request(port_, "GET", "/v1/episode/frame?index=0&camera=front&t=3&format=jpeg");
  ASSERT_EQ(jpeg.status, 200);
  const Image decoded = decode_jpeg(jpeg.body);
  EXPECT_EQ(decoded.width, 64);
  EXPECT_EQ(decoded.height, 48);

  const auto depth = http_request(port_, "GET", "/v1/episode/frame?index=0&camera=front_depth&t=5");
  ASSERT_EQ(depth.status, 200) << depth.body;
  const Image picture = decode_png(depth.body);
  const ColouredDepth expected = colour_map_depth(e.depth_mm[5], 64, 48);
  EXPECT_EQ(picture, expected.image);
  EXPECT_EQ(picture.at(0, 0, 0) + picture.at(0, 0, 1) + picture.at(0, 0, 2), 0);  // no reading
  EXPECT_NE(picture.at(5, 5, 0), picture.at(60, 40, 0));                          // near vs far
  EXPECT_EQ(depth.headers.at("x-depth-min-mm"), std::to_string(expected.min_mm));
  EXPECT_EQ(depth.headers.at("x-depth-max-mm"), std::to_string(500 + 40 * 63 + 10 * 47 + 25));
}

TEST_F(ViewTest, AudioIsServedAsWavOfTheWrittenLength) {
  const data::Episode e = testing::view_episode(0);
  const auto res = http_request(port_, "GET", "/v1/episode/audio.wav?index=0");
  ASSERT_EQ(res.status, 200) << res.body;
  EXPECT_EQ(res.headers.at("content-type"), "audio/wav");
  ASSERT_GT(res.body.size(), 44u);
  EXPECT_EQ(res.body.substr(0, 4), "RIFF");
  EXPECT_EQ(res.body.substr(8, 4), "WAVE");
  EXPECT_EQ(res.body.size(), 44u + 2 * e.audio.size());  // 16-bit PCM mono, plain header
  const AudioClip clip = audio::decode_wav(res.body);
  EXPECT_EQ(clip.sample_rate_hz, 16000);
  ASSERT_EQ(clip.samples.size(), e.audio.size());
  for (std::size_t i = 0; i < clip.samples.size(); i += 997) {
    EXPECT_NEAR(clip.samples[i], e.audio[i], 1.0 / 32767 + 1e-6) << "sample " << i;
  }
  EXPECT_NE(error_of(port_, "/v1/episode/audio.wav?index=1", 404).find("has no sound"),
            std::string::npos);
}

TEST_F(ViewTest, FramesFilterByCategoryActionAndInstructionText) {
  const nlohmann::json all = get_json(port_, "/v1/frames");
  EXPECT_EQ(all["total"], 10);
  EXPECT_EQ(all["count"], 10);
  EXPECT_EQ(all["categories"], nlohmann::json({{"move_forward", 3},
                                               {"no_target", 2},
                                               {"rotate_left", 2},
                                               {"rotate_right", 1},
                                               {"stop", 2}}));
  EXPECT_EQ(all["actions"], nlohmann::json({{"move", 5}, {"rotate", 5}}));
  const nlohmann::json stop = get_json(port_, "/v1/frames?category=stop");
  EXPECT_EQ(stop["count"], 2);
  ASSERT_EQ(stop["items"].size(), 2u);
  EXPECT_EQ(stop["items"][0]["name"], "0.35_from_ball_2.png");
  EXPECT_EQ(stop["items"][1]["name"], "0.30_from_medkit_2.png");
  EXPECT_EQ(stop["items"][0]["output"], R"({"action": "move", "params": {"distance": 0.0}})");
  EXPECT_EQ(get_json(port_, "/v1/frames?action=rotate")["count"], 5);
  EXPECT_EQ(get_json(port_, "/v1/frames?q=MEDICAL")["count"], 3);
  const nlohmann::json both = get_json(port_, "/v1/frames?category=move_forward&q=ball");
  ASSERT_EQ(both["items"].size(), 1u);
  EXPECT_EQ(both["items"][0]["name"], "1.50_from_ball_1.png");
  const nlohmann::json page = get_json(port_, "/v1/frames?offset=8&limit=5");
  EXPECT_EQ(page["count"], 10);
  EXPECT_EQ(page["items"].size(), 2u);
  EXPECT_EQ(get_json(port_, "/v1/frames?category=nonsense")["count"], 0);

  const auto records = testing::view_frame_records();
  const auto img =
      http_request(port_, "GET", "/v1/frames/image?name=" + records[3].image_file_name);
  ASSERT_EQ(img.status, 200) << img.body;
  EXPECT_EQ(img.headers.at("content-type"), "image/png");
  EXPECT_EQ(decode_png(img.body), testing::view_frame_image(3));
}

TEST_F(ViewTest, QaRowsListedAndFiltered) {
  const nlohmann::json qa = get_json(port_, "/v1/qa");
  EXPECT_EQ(qa["total"], 3);
  ASSERT_EQ(qa["items"].size(), 3u);
  EXPECT_EQ(qa["items"][0]["answer"], "yes");
  EXPECT_EQ(get_json(port_, "/v1/qa?q=colour")["count"], 1);
}

TEST_F(ViewTest, MalformedRequestsAnswer4xxSayingWhatIsWrong) {
  EXPECT_NE(error_of(port_, "/v1/episode?index=5", 404).find("no episode 5"), std::string::npos);
  EXPECT_NE(error_of(port_, "/v1/episode?index=abc", 400).find("index='abc'"), std::string::npos);
  EXPECT_NE(error_of(port_, "/v1/episode", 400).find("missing ?index"), std::string::npos);
  EXPECT_NE(error_of(port_, "/v1/episode/frame?index=0&camera=wrist&t=0", 404)
                .find("no camera 'wrist' (it has: front, overhead, front_depth)"),
            std::string::npos);
  EXPECT_NE(error_of(port_, "/v1/episode/frame?index=1&camera=front_depth&t=0", 404)
                .find("no camera 'front_depth'"),
            std::string::npos);
  EXPECT_NE(error_of(port_, "/v1/episode/frame?index=0&camera=front&t=40", 400)
                .find("t=40 out of range: episode 0 has 40 steps"),
            std::string::npos);
  EXPECT_NE(error_of(port_, "/v1/episode/frame?index=0&t=0", 400).find("missing ?camera"),
            std::string::npos);
  EXPECT_NE(error_of(port_, "/v1/episode/frame?index=0&camera=front&t=0&format=gif", 400)
                .find("format='gif'"),
            std::string::npos);
  EXPECT_NE(error_of(port_, "/v1/frames/image?name=../labels.csv", 400).find("refused"),
            std::string::npos);
  EXPECT_NE(error_of(port_, "/v1/frames/image?name=missing.png", 404).find("missing.png"),
            std::string::npos);
  EXPECT_NE(error_of(port_, "/v1/frames?limit=-3", 400).find("limit='-3'"), std::string::npos);
}

TEST_F(ViewTest, MissingEpisodeFileIsNamedAndTheServerKeepsServing) {
  fs::remove(dir_ / "episodes" / "demo_1.hdf5");
  const nlohmann::json list = get_json(port_, "/v1/episodes");
  ASSERT_EQ(list["episodes"].size(), 2u);
  EXPECT_FALSE(list["episodes"][0].contains("error"));
  EXPECT_NE(list["episodes"][1]["error"].get<std::string>().find("demo_1.hdf5"), std::string::npos)
      << list.dump();
  const std::string message = error_of(port_, "/v1/episode?index=1", 422);
  EXPECT_NE(message.find("demo_1.hdf5' (the file is missing)"), std::string::npos) << message;
  EXPECT_EQ(get_json(port_, "/v1/episode?index=0")["length"], 40);
  EXPECT_EQ(get_json(port_, "/healthz")["status"], "ok");
}

TEST_F(ViewTest, DamagedLabelsCsvIsNamedAndTheEpisodesStillServe) {
  EXPECT_EQ(get_json(port_, "/v1/frames")["count"], 10);
  std::ofstream(dir_ / "labels.csv", std::ios::trunc) << "file,label\nx.png,1\n";
  const std::string message = error_of(port_, "/v1/frames", 422);
  EXPECT_NE(message.find("labels.csv"), std::string::npos) << message;
  const nlohmann::json d = get_json(port_, "/v1/dataset");
  EXPECT_NE(d["frames"]["error"].get<std::string>().find("labels.csv"), std::string::npos);
  EXPECT_EQ(get_json(port_, "/v1/episodes")["count"], 2);
}

TEST_F(ViewTest, PageIsServedAtTheRoot) {
  const auto res = http_request(port_, "GET", "/");
  ASSERT_EQ(res.status, 200);
  EXPECT_NE(res.body.find("view.js"), std::string::npos);
}

TEST(ViewKinds, AFolderWithoutADatasetIsRefusedNamingTheFilesLookedFor) {
  const fs::path empty = vla::testing::fresh_dir("view/empty");
  try {
    ViewApi api(empty);
    FAIL() << "an empty folder was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("is not a dataset"), std::string::npos) << what;
    EXPECT_NE(what.find("episodes.hdf5"), std::string::npos) << what;
    EXPECT_NE(what.find("labels.csv"), std::string::npos) << what;
  }
}

TEST(ViewKinds, AFrameSetAloneServesFramesAndSaysItHasNoEpisodes) {
  const fs::path dir = vla::testing::fresh_dir("view/frames_only");
  fs::create_directories(dir / "images");
  data::write_frame_csv(dir / "labels.csv", testing::view_frame_records());
  EXPECT_EQ(dataset_kinds(dir), std::vector<std::string>{"frames"});
  ServerConfig config;
  config.port = 0;
  ViewServer server(config, dir);
  server.start();
  EXPECT_EQ(get_json(server.port(), "/v1/frames")["total"], 10);
  EXPECT_NE(error_of(server.port(), "/v1/episodes", 404).find("holds no episodes"),
            std::string::npos);
  server.stop();
}

}  // namespace
}  // namespace vla::serve
