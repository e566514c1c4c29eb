// The seed-001 offline metrics against hand-computed cases: pose simulation, Riemannian
// distance, prediction validity (invalid → [0, 0]), majority voting, categories, Wilson
// intervals and the 80/20 split.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "vla/core/error.h"
#include "vla/data/split.h"
#include "vla/eval/command_category.h"
#include "vla/eval/polar_vote.h"
#include "vla/eval/pose_simulation.h"
#include "vla/eval/riemannian_distance.h"
#include "vla/eval/wilson_interval.h"

namespace vla::eval {
namespace {

constexpr double kTenDeg = 10.0 * std::numbers::pi / 180.0;

JsonCommand move(double d) {
  return {JsonCommand::Kind::kMove, d, 0, false};
}
JsonCommand rotate(double deg, bool cw) {
  return {JsonCommand::Kind::kRotate, 0, deg, cw};
}

TEST(RiemannianDistance, HandComputedCases) {
  EXPECT_DOUBLE_EQ(riemannian_distance({1, 0, 0}, {0, 0, 0}), 1.0);
  EXPECT_DOUBLE_EQ(riemannian_distance({3, 4, 0}, {0, 0, 0}), 5.0);
  EXPECT_DOUBLE_EQ(riemannian_distance({0, 0, 0.5}, {0, 0, 0}), 0.5);
  // alpha weighs the squared rotation: sqrt(4 * 0.25) = 1.
  EXPECT_DOUBLE_EQ(riemannian_distance({0, 0, 0.5}, {0, 0, 0}, 4.0), 1.0);
  // sqrt(1^2 + 2^2 + 1 * 2^2) = 3.
  EXPECT_DOUBLE_EQ(riemannian_distance({1, 2, 2}, {0, 0, 0}), 3.0);
  EXPECT_DOUBLE_EQ(riemannian_distance({1, 2, 2}, {1, 2, 2}), 0.0);
  EXPECT_THROW(riemannian_distance({}, {}, -1.0), Error);
}

TEST(PoseSimulation, SeedUpdateRule) {
  // Move from (0, 0, 0): along x.
  Pose2D p = update_pose({}, {1.5, 0});
  EXPECT_DOUBLE_EQ(p.x, 1.5);
  EXPECT_DOUBLE_EQ(p.y, 0.0);
  EXPECT_DOUBLE_EQ(p.theta, 0.0);
  // Rotate only changes theta.
  p = update_pose({}, {0, kTenDeg});
  EXPECT_DOUBLE_EQ(p.x, 0.0);
  EXPECT_DOUBLE_EQ(p.theta, kTenDeg);
  // Turn left 90° then drive 2 m: (0, 2, pi/2).
  p = simulate_pose({{0, std::numbers::pi / 2}, {2, 0}});
  EXPECT_NEAR(p.x, 0.0, 1e-12);
  EXPECT_NEAR(p.y, 2.0, 1e-12);
  EXPECT_NEAR(p.theta, std::numbers::pi / 2, 1e-12);
  // The seed's "error" case (both components set) and [0, 0] leave the pose unchanged.
  p = update_pose({1, 1, 0.3}, {1.0, 0.2});
  EXPECT_DOUBLE_EQ(p.x, 1.0);
  EXPECT_DOUBLE_EQ(p.y, 1.0);
  EXPECT_DOUBLE_EQ(p.theta, 0.3);
  p = update_pose({1, 1, 0.3}, {0, 0});
  EXPECT_DOUBLE_EQ(p.x, 1.0);
  EXPECT_DOUBLE_EQ(p.theta, 0.3);
}

TEST(PolarPrediction, ValidCommandsBecomePolarCoordinates) {
  PolarPrediction m =
      polar_of_prediction(R"({"action": "move", "params": {"distance": 1.5}})", move(1.0));
  EXPECT_TRUE(m.valid);
  EXPECT_EQ(m.polar, (Polar{1.5, 0.0}));
  // Clockwise is a negative (CCW-positive) angle.
  PolarPrediction r = polar_of_prediction(
      R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": true}})", rotate(10, false));
  EXPECT_TRUE(r.valid);
  EXPECT_DOUBLE_EQ(r.polar.distance, 0.0);
  EXPECT_NEAR(r.polar.angle, -kTenDeg, 1e-12);
}

TEST(PolarPrediction, InvalidPredictionsBecomeZeroZero) {
  for (const char* bad : {"", "not json", R"({"action": "jump", "params": {}})",
                          R"({"action": "move"})", R"({"action": "move", "params": {"d": 1}})"}) {
    PolarPrediction p = polar_of_prediction(bad, move(1.0));
    EXPECT_FALSE(p.valid) << bad;
    EXPECT_FALSE(p.schema_valid) << bad;
    EXPECT_EQ(p.polar, (Polar{0.0, 0.0})) << bad;
  }
  // Schema-valid but lacking the label's parameter keys (the seed's check): [0, 0] too.
  const std::string turn =
      R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": false}})";
  PolarPrediction p = polar_of_prediction(turn, move(1.0));
  EXPECT_TRUE(p.schema_valid);
  EXPECT_FALSE(p.valid);
  EXPECT_EQ(p.polar, (Polar{0.0, 0.0}));
  // ...unless the key check is switched off.
  p = polar_of_prediction(turn, move(1.0), /*require_label_keys=*/false);
  EXPECT_TRUE(p.valid);
  EXPECT_NEAR(p.polar.angle, 3 * kTenDeg, 1e-12);
}

TEST(VotePolar, MostFrequentWinsTiesGoToFirstSeen) {
  const Polar a{1.5, 0}, b{0, kTenDeg}, zero{0, 0};
  EXPECT_EQ(vote_polar({a, b, a, zero, b, a}), 0u);
  EXPECT_EQ(vote_polar({b, a, a, b}), 0u);  // 2-2 tie: b came first
  EXPECT_EQ(vote_polar({a, b, b}), 1u);
  // Invalid samples vote as [0, 0] (seed): three broken samples beat two good ones.
  EXPECT_EQ(vote_polar({a, zero, zero, a, zero}), 1u);
  EXPECT_EQ(vote_polar({a}), 0u);
  EXPECT_THROW(vote_polar({}), Error);
  // "1.5" and "1.50" are one signature.
  const auto p1 =
      polar_of_prediction(R"({"action": "move", "params": {"distance": 1.5}})", move(1.0));
  const auto p2 =
      polar_of_prediction(R"({"action": "move", "params": {"distance": 1.50}})", move(1.0));
  EXPECT_EQ(vote_polar({b, p1.polar, p2.polar}), 1u);
}

TEST(OfflineProtocol, InvalidMajorityScoresAsNotMoving) {
  // Label: move 1.5 m. Seven of ten samples are garbage → the vote elects [0, 0]; the robot
  // "stays" at the origin, so d = 1.5 and the distance error is −1.5 m.
  const auto label = move(1.5);
  std::vector<Polar> polars;
  for (int i = 0; i < 10; ++i) {
    const std::string text =
        i < 3 ? R"({"action": "move", "params": {"distance": 1.4}})" : "{broken";
    polars.push_back(polar_of_prediction(text, label).polar);
  }
  const Polar win = polars[vote_polar(polars)];
  EXPECT_EQ(win, (Polar{0, 0}));
  const Pose2D pred = simulate_pose({win}), truth = simulate_pose({polar_of(label)});
  EXPECT_DOUBLE_EQ(riemannian_distance(pred, truth), 1.5);
  EXPECT_DOUBLE_EQ(win.distance - polar_of(label).distance, -1.5);
  // Rotation label 10° left, prediction 10° right: d = 20° in radians.
  const Pose2D l = simulate_pose({polar_of(rotate(10, false))});
  const Pose2D r = simulate_pose({polar_of(rotate(10, true))});
  EXPECT_NEAR(riemannian_distance(r, l), 2 * kTenDeg, 1e-12);
}

TEST(CommandCategory, SeedLabelsMapToTheirCategories) {
  EXPECT_EQ(command_category(rotate(30, false)), "not_visible");
  EXPECT_EQ(command_category(rotate(10, false)), "left");
  EXPECT_EQ(command_category(rotate(10, true)), "right");
  EXPECT_EQ(command_category(move(1.2)), "centre");
  EXPECT_EQ(command_category(move(0.0)), "stop");
}

TEST(CommandCategory, VoteIsLabelFreeAndDoesNotPoolMismatchedKinds) {
  // Label: move 1.5 m (centre). Six samples move, each by a different distance; four rotate 30°
  // left. The seed's polar vote maps the rotations (wrong kind for the label) to [0, 0], where
  // they pool and win — its winner is a rotation, category not_visible. The category vote counts
  // what the samples decide: six moves forward beat four search turns.
  const auto label = move(1.5);
  std::vector<Polar> polars;
  std::vector<std::optional<JsonCommand>> commands;
  for (int i = 0; i < 10; ++i) {
    const auto c = i < 4 ? rotate(30, false) : move(1.0 + 0.1 * i);
    const PolarPrediction p = polar_of_prediction(c.to_json_text(), label);
    polars.push_back(p.polar);
    commands.push_back(p.command);
  }
  EXPECT_EQ(command_category(*commands[vote_polar(polars)]), "not_visible");
  const auto win = vote_category(commands);
  ASSERT_TRUE(win);
  EXPECT_EQ(command_category(*commands[*win]), "centre");
  EXPECT_EQ(*win, 4u);  // no move signature repeats: the first move stands for the category
}

TEST(CommandCategory, VoteTiesInvalidSamplesAndSignatures) {
  // 2 × left, 2 × right, 1 invalid: a tie between categories goes to the one seen first.
  std::vector<std::optional<JsonCommand>> c = {std::nullopt, rotate(10, true), rotate(10, false),
                                               rotate(10, false), rotate(10, true)};
  EXPECT_EQ(vote_category(c), std::optional<std::size_t>(1));
  // Within the winning category the most frequent signature stands for it.
  c = {move(0.5), move(2.0), move(2.0), rotate(30, false)};
  EXPECT_EQ(vote_category(c), std::optional<std::size_t>(1));
  // Stop (move 0) and centre are different decisions.
  c = {move(0.0), move(0.0), move(1.0)};
  EXPECT_EQ(command_category(*c[*vote_category(c)]), "stop");
  EXPECT_EQ(vote_category({std::nullopt, std::nullopt}), std::nullopt);
  EXPECT_EQ(vote_category({}), std::nullopt);
}

TEST(WilsonInterval, KnownValues) {
  // Reference values from the closed form (z = 1.959964).
  struct Case {
    long long s, n;
    double lo, hi;
  };
  for (const Case& c : {Case{8, 10, 0.4901625, 0.9433178}, Case{0, 10, 0.0, 0.2775328},
                        Case{10, 10, 0.7224672, 1.0}, Case{50, 100, 0.4038315, 0.5961685},
                        Case{1, 3, 0.0614919, 0.7923404}}) {
    const Interval i = wilson_interval(c.s, c.n);
    EXPECT_NEAR(i.lo, c.lo, 1e-6) << c.s << "/" << c.n;
    EXPECT_NEAR(i.hi, c.hi, 1e-6) << c.s << "/" << c.n;
  }
  const Interval none = wilson_interval(0, 0);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_EQ(none.hi, 1.0);
  EXPECT_THROW(wilson_interval(4, 3), Error);
  EXPECT_THROW(wilson_interval(-1, 3), Error);
}

TEST(DataSplit, EightyTwentyDeterministicDisjoint) {
  const data::Split s = data::split_indices(1050, 0.2, 42);
  EXPECT_EQ(s.test.size(), 210u);
  EXPECT_EQ(s.train.size(), 840u);
  std::set<std::size_t> all(s.test.begin(), s.test.end());
  all.insert(s.train.begin(), s.train.end());
  EXPECT_EQ(all.size(), 1050u);
  EXPECT_EQ(*all.rbegin(), 1049u);
  EXPECT_TRUE(std::is_sorted(s.test.begin(), s.test.end()));
  EXPECT_EQ(data::split_indices(1050, 0.2, 42).test, s.test);
  EXPECT_NE(data::split_indices(1050, 0.2, 43).test, s.test);
  // Not simply the last 20%.
  EXPECT_LT(s.test.front(), 840u);
  EXPECT_TRUE(data::split_indices(0, 0.2, 42).test.empty());
  EXPECT_THROW(data::split_indices(10, 1.5, 42), Error);
  EXPECT_THROW(data::split_indices(10, -0.1, 42), Error);
}

}  // namespace
}  // namespace vla::eval
