#include "vla/core/json_command.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>
#include <string>

namespace vla {
namespace {

TEST(JsonCommand, ParsesSeedExamples) {
  auto move = parse_json_command(R"({"action": "move", "params": {"distance": 1.5}})");
  ASSERT_TRUE(move.command) << move.reason;
  EXPECT_EQ(move.command->kind, JsonCommand::Kind::kMove);
  EXPECT_DOUBLE_EQ(move.command->distance_m, 1.5);
  EXPECT_EQ(move.command->signature(), (std::pair<double, double>{1.5, 0.0}));
  auto rotate =
      parse_json_command(R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": true}})");
  ASSERT_TRUE(rotate.command) << rotate.reason;
  EXPECT_TRUE(rotate.command->is_clockwise);
  EXPECT_EQ(rotate.command->angle_deg, 10.0);
  EXPECT_NEAR(rotate.command->signed_angle_rad(), -10 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(rotate.command->signature().second, -10 * std::numbers::pi / 180, 1e-12);
  EXPECT_EQ(*parse_json_command(R"({"params": {"distance": 0}, "action": "move"})").command,
            JsonCommand::move(0.0));
  EXPECT_TRUE(JsonCommand::move(0.0).is_stop());
  EXPECT_FALSE(JsonCommand::rotate(0.0, false).is_stop());
}

// The radian conversions are the ones the drive controller (angle·(π/180)) and the votes and
// metrics (angle·π/180) always used, bit for bit: 12° is a value where the two differ.
TEST(JsonCommand, RadiansKeepEachUsersRounding) {
  const JsonCommand c = JsonCommand::rotate(12.0, false);
  ASSERT_NE(12.0 * (std::numbers::pi / 180.0), 12.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(c.signed_angle_rad(), 12.0 * (std::numbers::pi / 180.0));
  EXPECT_EQ(c.signature().second, 12.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(JsonCommand::rotate(12.0, true).signed_angle_rad(), -c.signed_angle_rad());
  EXPECT_EQ(JsonCommand::move(2.0).signed_angle_rad(), 0.0);
}

struct PrintCase {
  JsonCommand command;
  const char* text;
};

// Parameters print as letters, digits, dots and underscores (CTest names the tests by them).
std::string plain(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.') {
      out += c;
    } else if (!out.empty() && out.back() != '_') {
      out += '_';
    }
  }
  return out;
}

// The value printed, not the text: move(0.0) and move(-0.0) print the same text.
void PrintTo(const PrintCase& c, std::ostream* os) {
  char value[40];
  const JsonCommand& m = c.command;
  const double v = m.kind == JsonCommand::Kind::kMove ? m.distance_m : m.angle_deg;
  std::snprintf(value, sizeof value, "%s%.17g", std::signbit(v) ? "minus" : "", std::abs(v));
  *os << (m.kind == JsonCommand::Kind::kMove ? "move_" : "rotate_") << value
      << (m.kind == JsonCommand::Kind::kMove ? ""
          : m.is_clockwise                   ? "_cw"
                                             : "_ccw");
}

class JsonCommandPrints : public ::testing::TestWithParam<PrintCase> {};

// The texts the nav world's printer (sim::to_json of NavCommand) produced, the one whose text is
// in every recorded dataset (frame CSV labels, episode actions_text, DAgger labels) and so in the
// JSON head's training targets. policy::JsonCommand::to_json_text printed differently where
// noted: integral distances without a decimal ("2"), near-integral angles as integers ("10" for
// 9.999), and halves of a hundredth rounded by printf ("0.12" for 0.125).
TEST_P(JsonCommandPrints, AsTheRecordedLabels) {
  EXPECT_EQ(GetParam().command.to_json_text(), GetParam().text);
  // Every printed text parses (not always back to itself: "10.0" is read as 10 and printed "10").
  const JsonCommandParse back = parse_json_command(GetParam().text);
  EXPECT_TRUE(back.command) << back.reason;
}

INSTANTIATE_TEST_SUITE_P(
    Texts, JsonCommandPrints,
    ::testing::Values(
        PrintCase{JsonCommand::move(0.0), R"({"action": "move", "params": {"distance": 0.0}})"},
        PrintCase{JsonCommand::move(-0.0), R"({"action": "move", "params": {"distance": 0.0}})"},
        PrintCase{JsonCommand::move(0.5), R"({"action": "move", "params": {"distance": 0.5}})"},
        PrintCase{JsonCommand::move(1.0), R"({"action": "move", "params": {"distance": 1.0}})"},
        PrintCase{JsonCommand::move(1.9), R"({"action": "move", "params": {"distance": 1.9}})"},
        PrintCase{JsonCommand::move(1.92), R"({"action": "move", "params": {"distance": 1.92}})"},
        PrintCase{JsonCommand::move(1.925), R"({"action": "move", "params": {"distance": 1.93}})"},
        PrintCase{JsonCommand::move(0.125), R"({"action": "move", "params": {"distance": 0.13}})"},
        PrintCase{JsonCommand::move(0.005), R"({"action": "move", "params": {"distance": 0.01}})"},
        PrintCase{JsonCommand::move(2.0), R"({"action": "move", "params": {"distance": 2.0}})"},
        PrintCase{JsonCommand::move(4.999), R"({"action": "move", "params": {"distance": 5.0}})"},
        PrintCase{JsonCommand::move(9.999), R"({"action": "move", "params": {"distance": 10.0}})"},
        PrintCase{JsonCommand::move(12.345),
                  R"({"action": "move", "params": {"distance": 12.35}})"},
        PrintCase{JsonCommand::move(1.57), R"({"action": "move", "params": {"distance": 1.57}})"},
        PrintCase{JsonCommand::move(3.14159),
                  R"({"action": "move", "params": {"distance": 3.14}})"},
        PrintCase{JsonCommand::rotate(0, false),
                  R"({"action": "rotate", "params": {"angle": 0, "is_clockwise": false}})"},
        PrintCase{JsonCommand::rotate(10, true),
                  R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": true}})"},
        PrintCase{JsonCommand::rotate(30, false),
                  R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": false}})"},
        PrintCase{JsonCommand::rotate(180, true),
                  R"({"action": "rotate", "params": {"angle": 180, "is_clockwise": true}})"},
        PrintCase{JsonCommand::rotate(12.5, false),
                  R"({"action": "rotate", "params": {"angle": 12.5, "is_clockwise": false}})"},
        PrintCase{JsonCommand::rotate(0.25, true),
                  R"({"action": "rotate", "params": {"angle": 0.25, "is_clockwise": true}})"},
        PrintCase{JsonCommand::rotate(9.999, false),
                  R"({"action": "rotate", "params": {"angle": 10.0, "is_clockwise": false}})"},
        PrintCase{JsonCommand::rotate(10.0000001, true),
                  R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": true}})"},
        PrintCase{JsonCommand::rotate(45.125, false),
                  R"({"action": "rotate", "params": {"angle": 45.13, "is_clockwise": false}})"},
        PrintCase{JsonCommand::rotate(1.005, true),
                  R"({"action": "rotate", "params": {"angle": 1.0, "is_clockwise": true}})"},
        PrintCase{JsonCommand::rotate(179.99, false),
                  R"({"action": "rotate", "params": {"angle": 179.99, "is_clockwise": false}})"}));

TEST(JsonCommand, LimitsOnlyWhenGiven) {
  const std::string far = R"({"action": "move", "params": {"distance": 7}})";
  const std::string wide =
      R"({"action": "rotate", "params": {"angle": 200, "is_clockwise": true}})";
  // Without limits (the policy, eval and the safety layer's parse): any finite command.
  EXPECT_EQ(*parse_json_command(far).command, JsonCommand::move(7.0));
  EXPECT_EQ(*parse_json_command(wide).command, JsonCommand::rotate(200.0, true));
  // With the nav world's limits, what its env executes.
  const JsonCommandParse moved = parse_json_command(far, JsonCommandLimits{});
  EXPECT_FALSE(moved.command);
  EXPECT_EQ(moved.reason, "distance 7.0 m exceeds the limit of 5.0 m");
  const JsonCommandParse turned = parse_json_command(wide, JsonCommandLimits{});
  EXPECT_FALSE(turned.command);
  EXPECT_EQ(turned.reason, "angle 200.0 degrees exceeds the limit of 180.0");
  EXPECT_TRUE(parse_json_command(far, JsonCommandLimits{7.0, 180.0}).command);  // inclusive
}

TEST(JsonCommand, ShortenMoveCutsOnlyLongerMoves) {
  const std::string far = JsonCommand::move(1.57).to_json_text();
  EXPECT_EQ(shorten_move(far, 0.6), JsonCommand::move(0.6).to_json_text());
  EXPECT_EQ(shorten_move(far, 2.0), far);  // shorter than the limit
  EXPECT_EQ(shorten_move(far, 0.0), far);  // no limit
  const std::string turn = JsonCommand::rotate(30, false).to_json_text();
  EXPECT_EQ(shorten_move(turn, 0.1), turn);
  EXPECT_EQ(shorten_move("not json", 0.1), "not json");  // the env rejects and counts it
  // A move beyond the nav world's default limit stays as written, as before: the env rejects it.
  const std::string beyond = R"({"action": "move", "params": {"distance": 7}})";
  EXPECT_EQ(shorten_move(beyond, 1.0), beyond);
}

struct BadCase {
  const char* text;
  const char* reason_part;
};

void PrintTo(const BadCase& c, std::ostream* os) {
  *os << plain(c.text);
}

class JsonCommandRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(JsonCommandRejects, WithReason) {
  const auto parsed = parse_json_command(GetParam().text, JsonCommandLimits{});
  EXPECT_FALSE(parsed.command) << GetParam().text;
  EXPECT_NE(parsed.reason.find(GetParam().reason_part), std::string::npos)
      << "reason: " << parsed.reason;
  if (std::string(GetParam().reason_part) != "exceeds the limit") {
    EXPECT_FALSE(parse_json_command(GetParam().text).command) << "without limits too";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Bad, JsonCommandRejects,
    ::testing::Values(
        BadCase{R"({"action": "move", "params": {"distance": NaN}})", "not valid JSON"},
        BadCase{R"({"action": "move", "params": {"distance": -0.5}})", ">= 0"},
        BadCase{R"({"action": "move", "params": {"distance": 50}})", "exceeds the limit"},
        BadCase{R"({"action": "jump", "params": {"height": 1}})", "unknown action"},
        BadCase{R"({"action": "move"})", "missing object 'params'"},
        BadCase{R"({"action": "move", "params": {}})", "missing params.distance"},
        BadCase{R"({"action": "move", "params": {"distance": "1.5"}})", "must be a number"},
        BadCase{R"({"action": "move", "params": {"distance": true}})", "must be a number"},
        BadCase{R"({"action": "move", "params": {"distance": 1, "x": 2}})",
                "unknown move parameter 'x'"},
        BadCase{R"({"action": "move", "params": {"distance": 1}, "extra": 1})",
                "unknown key 'extra'"},
        BadCase{R"({"action": "rotate", "params": {"angle": 10}})", "is_clockwise"},
        BadCase{R"({"action": "rotate", "params": {"angle": 720, "is_clockwise": false}})",
                "exceeds the limit"},
        BadCase{R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": "yes"}})",
                "true or false"},
        BadCase{R"({"action": "rotate", "params": {"angle": -10, "is_clockwise": true}})",
                "use is_clockwise"},
        BadCase{R"({"params": {"distance": 1}})", "missing string 'action'"},
        BadCase{R"([1, 2])", "JSON object"}, BadCase{"move forward 2 m", "not valid JSON"},
        BadCase{R"({"action": "move", "params": {"distance": 1e400}})", ""}));

}  // namespace
}  // namespace vla
