#include "vla/sim/registry.h"

#include <gtest/gtest.h>

#include "vla/core/error.h"

namespace vla::sim {
namespace {

TEST(Registry, MakesNavAndNamesKnownWorldsOnError) {
  auto env = make_env("nav");
  ASSERT_NE(env, nullptr);
  EXPECT_EQ(env->control_hz(), 10.0);
  EXPECT_GE(env->physics_hz(), 200.0);
  try {
    make_env("moon");
    FAIL() << "expected vla::Error";
  } catch (const vla::Error& e) {
    EXPECT_NE(std::string(e.what()).find("nav"), std::string::npos);
  }
}

}  // namespace
}  // namespace vla::sim
