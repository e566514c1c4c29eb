#include "vla/sim/nav_command.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace vla::sim {
namespace {

TEST(NavCommand, ParsesSeedExamples) {
  auto move = parse_nav_command(R"({"action": "move", "params": {"distance": 1.5}})");
  ASSERT_TRUE(move.command) << move.reason;
  EXPECT_EQ(move.command->kind, NavCommand::Kind::kMove);
  EXPECT_DOUBLE_EQ(move.command->distance_m, 1.5);

  auto rotate =
      parse_nav_command(R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": true}})");
  ASSERT_TRUE(rotate.command) << rotate.reason;
  EXPECT_TRUE(rotate.command->clockwise);
  EXPECT_NEAR(rotate.command->angle_rad, 10 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(rotate.command->signed_angle_rad(), -10 * std::numbers::pi / 180, 1e-12);
}

TEST(NavCommand, CanonicalTextMatchesSeedCsv) {
  EXPECT_EQ(to_json(NavCommand::move(1.92)), R"({"action": "move", "params": {"distance": 1.92}})");
  EXPECT_EQ(to_json(NavCommand::move(1.9)), R"({"action": "move", "params": {"distance": 1.9}})");
  EXPECT_EQ(to_json(NavCommand::move(0.0)), R"({"action": "move", "params": {"distance": 0.0}})");
  EXPECT_EQ(to_json(NavCommand::rotate_deg(30, false)),
            R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": false}})");
  // The canonical text parses back to the same command.
  const NavCommand c = NavCommand::rotate_deg(10, true);
  EXPECT_EQ(*parse_nav_command(to_json(c)).command, c);
}

TEST(NavCommand, ShortenMoveCutsOnlyLongerMoves) {
  const std::string far = to_json(NavCommand::move(1.57));
  EXPECT_EQ(shorten_move(far, 0.6), to_json(NavCommand::move(0.6)));
  EXPECT_EQ(shorten_move(far, 2.0), far);  // shorter than the limit
  EXPECT_EQ(shorten_move(far, 0.0), far);  // no limit
  const std::string turn = to_json(NavCommand::rotate_deg(30, false));
  EXPECT_EQ(shorten_move(turn, 0.1), turn);
  EXPECT_EQ(shorten_move("not json", 0.1), "not json");  // the env rejects and counts it
}

struct BadCase {
  const char* text;
  const char* reason_part;
};

class NavCommandRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(NavCommandRejects, WithReason) {
  const auto parsed = parse_nav_command(GetParam().text);
  EXPECT_FALSE(parsed.command) << GetParam().text;
  EXPECT_NE(parsed.reason.find(GetParam().reason_part), std::string::npos)
      << "reason: " << parsed.reason;
}

INSTANTIATE_TEST_SUITE_P(
    Bad, NavCommandRejects,
    ::testing::Values(
        BadCase{R"({"action": "move", "params": {"distance": NaN}})", "not valid JSON"},
        BadCase{R"({"action": "move", "params": {"distance": -0.5}})", ">= 0"},
        BadCase{R"({"action": "move", "params": {"distance": 50}})", "exceeds the limit"},
        BadCase{R"({"action": "jump", "params": {"height": 1}})", "unknown action"},
        BadCase{R"({"action": "move"})", "missing object 'params'"},
        BadCase{R"({"action": "move", "params": {}})", "missing params.distance"},
        BadCase{R"({"action": "move", "params": {"distance": "1.5"}})", "must be a number"},
        BadCase{R"({"action": "rotate", "params": {"angle": 10}})", "is_clockwise"},
        BadCase{R"({"action": "rotate", "params": {"angle": 720, "is_clockwise": false}})",
                "exceeds the limit"},
        BadCase{R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": "yes"}})",
                "true or false"},
        BadCase{R"({"params": {"distance": 1}})", "missing string 'action'"},
        BadCase{R"([1, 2])", "JSON object"}, BadCase{"move forward 2 m", "not valid JSON"},
        BadCase{R"({"action": "move", "params": {"distance": 1e400}})", ""}));

}  // namespace
}  // namespace vla::sim
