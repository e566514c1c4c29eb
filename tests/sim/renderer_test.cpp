#include "vla/sim/renderer.h"

#include <gtest/gtest.h>

#include <future>
#include <memory>
#include <thread>

#include "vla/core/error.h"
#include "vla/sim/smoke_scene.h"

namespace vla::sim {
namespace {

double pixel_variance(const Image& image) {
  double sum = 0.0, sum_sq = 0.0;
  for (std::uint8_t v : image.pixels) {
    sum += v;
    sum_sq += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(image.pixels.size());
  return sum_sq / n - (sum / n) * (sum / n);
}

TEST(Renderer, SmokeFrameIsNotBlank) {
  auto model = Model::from_xml(smoke_scene_xml(160, 120));
  Data data(model);
  mj_forward(model->get(), data.get());
  Renderer renderer(model, 160, 120);
  const Image frame = renderer.render(data.get(), kSmokeCamera);
  ASSERT_EQ(frame.width, 160);
  ASSERT_EQ(frame.height, 120);
  ASSERT_EQ(frame.channels, 3);
  EXPECT_GT(pixel_variance(frame), 200.0);
}

// A renderer used on one thread and destroyed on another, then a new one on the first thread
// (vla serve: the frame thread renders, a request thread resets the env, which rebuilds its
// renderer). Crashed in OSMesaMakeCurrent when a context stayed current after render().
TEST(Renderer, DestroyedOnAnotherThreadThenRenderingAgainWorks) {
  auto model = Model::from_xml(smoke_scene_xml(64, 48));
  Data data(model);
  mj_forward(model->get(), data.get());
  auto first = std::make_unique<Renderer>(model, 64, 48);
  Image a, b;
  std::promise<void> rendered, destroyed;
  std::thread frames([&] {  // one thread throughout, as the server's frame thread
    a = first->render(data.get(), kSmokeCamera);
    rendered.set_value();
    destroyed.get_future().wait();
    Renderer second(model, 64, 48);
    b = second.render(data.get(), kSmokeCamera);
  });
  rendered.get_future().wait();
  first.reset();  // here, on the main thread
  destroyed.set_value();
  frames.join();
  EXPECT_EQ(a.pixels, b.pixels);
}

TEST(Renderer, SameSceneGivesIdenticalBytes) {
  auto model = Model::from_xml(smoke_scene_xml(128, 96));
  Data data(model);
  mj_forward(model->get(), data.get());
  Renderer first(model, 128, 96);
  Renderer second(model, 128, 96);  // a second GL context in the same process
  const Image a = first.render(data.get(), kSmokeCamera);
  const Image b = first.render(data.get(), kSmokeCamera);
  const Image c = second.render(data.get(), kSmokeCamera);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_EQ(a.pixels, c.pixels);
}

TEST(Renderer, TopRowIsSkyAndBottomRowIsFloor) {
  // Guards the bottom-up read-back flip: the camera looks down at the floor, so the bottom of
  // the image shows the (bright/dark checker) floor and the top shows the dark background.
  auto model = Model::from_xml(smoke_scene_xml(64, 64));
  Data data(model);
  mj_forward(model->get(), data.get());
  Renderer renderer(model, 64, 64);
  DepthImage depth;
  renderer.render(data.get(), kSmokeCamera, &depth);
  ASSERT_EQ(depth.width, 64);
  // The floor near the camera is closer than the floor (or far plane) at the top of the frame.
  EXPECT_LT(depth.at(32, 63), depth.at(32, 0));
  EXPECT_GT(depth.at(32, 63), 0.5f);
  EXPECT_LT(depth.at(32, 63), 3.0f);
}

TEST(Renderer, RejectsSizeBeyondOffscreenBuffer) {
  auto model = Model::from_xml(smoke_scene_xml(64, 64));
  EXPECT_THROW(Renderer(model, 1024, 64), vla::Error);
}

TEST(Renderer, UnknownCameraNamesKnownOnes) {
  auto model = Model::from_xml(smoke_scene_xml(64, 64));
  Data data(model);
  Renderer renderer(model, 64, 64);
  try {
    renderer.render(data.get(), "nope");
    FAIL() << "expected vla::Error";
  } catch (const vla::Error& e) {
    EXPECT_NE(std::string(e.what()).find("main"), std::string::npos) << e.what();
  }
}

TEST(Model, BadXmlIsBadFile) {
  try {
    Model::from_xml("<mujoco><worldbody><geom type='nonsense'/></worldbody></mujoco>", "t.xml");
    FAIL() << "expected vla::Error";
  } catch (const vla::Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile);
    EXPECT_NE(std::string(e.what()).find("t.xml"), std::string::npos);
  }
}

}  // namespace
}  // namespace vla::sim
