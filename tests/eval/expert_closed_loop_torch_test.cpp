// The scripted expert under the closed-loop protocol (the ceiling a cloned policy can reach):
// it succeeds on the same plan and success rule a policy is judged by; failure classes add up.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/json_command.h"
#include "vla/eval/closed_loop.h"
#include "vla/eval/failure_classes.h"
#include "vla/eval/step_trace_csv.h"

namespace vla::eval {
namespace {

ClosedLoopConfig expert_config() {
  ClosedLoopConfig c;
  c.episodes_per_target = 1;
  c.image_width = 32;  // the expert reads geometry; small frames keep the test fast
  c.image_height = 32;
  c.gif_episodes = 0;
  return c;
}

TEST(ExpertClosedLoop, TwistAndJsonExpertsReachEveryTarget) {
  for (const char* interface : {"twist", "json"}) {
    const ClosedLoopResult r = run_closed_loop_expert(interface, expert_config());
    EXPECT_EQ(r.interface, interface);
    ASSERT_EQ(r.episodes.size(), 3u);
    for (const EpisodeResult& e : r.episodes) {
      EXPECT_TRUE(e.success) << interface << " expert, target " << e.target << ", seed " << e.seed
                             << ": distance " << e.final_distance_m << " m, bearing "
                             << e.final_bearing_deg << " deg, steps " << e.steps;
    }
    EXPECT_EQ(classify_failures(r.episodes, r.config).failed, 0);
  }
  EXPECT_THROW(run_closed_loop_expert("joint", expert_config()), Error);
}

// --max-move: no move the env executes is longer than the limit, and the expert, which re-plans
// after each command, still reaches every target (with more commands than unclipped).
TEST(ExpertClosedLoop, MaxMoveClipsEveryMoveAndTheJsonExpertStillArrives) {
  const ClosedLoopResult whole = run_closed_loop_expert("json", expert_config());
  ClosedLoopConfig cfg = expert_config();
  cfg.max_move_m = 0.5;
  double longest = 0.0;
  int moves = 0;
  const ClosedLoopResult r = run_closed_loop_expert("json", cfg, {}, [&](const StepTrace& t) {
    const auto c = parse_json_command(t.command).command;
    ASSERT_TRUE(c) << t.command;
    if (c->kind == JsonCommand::Kind::kMove && c->distance_m > 0) {
      longest = std::max(longest, c->distance_m);
      ++moves;
    }
  });
  ASSERT_EQ(r.episodes.size(), 3u);
  int steps = 0, steps_whole = 0;
  for (std::size_t i = 0; i < r.episodes.size(); ++i) {
    EXPECT_TRUE(r.episodes[i].success) << r.episodes[i].target;
    steps += r.episodes[i].steps;
    steps_whole += whole.episodes[i].steps;
  }
  EXPECT_GT(moves, 0);
  EXPECT_LE(longest, 0.5);
  EXPECT_GT(steps, steps_whole);  // the starts are 1-4 m away: some move was cut
  cfg.max_move_m = -1;
  EXPECT_THROW(run_closed_loop_expert("json", cfg), Error);
}

// The trace sees every env step once, in order, with the state the driver acted on: driven by
// the expert itself, the action sent is the expert's action in that state.
TEST(ExpertClosedLoop, StepTraceRecordsEveryStepWithTheExpertsActionThere) {
  ClosedLoopConfig cfg = expert_config();
  cfg.targets = {"medkit", "ball"};
  const std::string path = (vla::testing::fresh_dir("closed_loop_trace") / "trace.csv").string();
  std::vector<StepTrace> rows;
  {
    StepTraceCsv csv(path);
    const ClosedLoopResult r = run_closed_loop_expert("twist", cfg, {}, [&](const StepTrace& t) {
      rows.push_back(t);
      csv.write(t);
    });
    ASSERT_EQ(r.episodes.size(), 2u);
    std::size_t expected = 0;
    for (const EpisodeResult& e : r.episodes) expected += static_cast<std::size_t>(e.steps);
    ASSERT_EQ(rows.size(), expected);
    int episode = 0, step = 0;
    for (const StepTrace& t : rows) {
      if (t.episode != episode) {
        EXPECT_EQ(t.episode, episode + 1);
        EXPECT_EQ(step, r.episodes[static_cast<std::size_t>(episode)].steps);
        episode = t.episode;
        step = 0;
      }
      EXPECT_EQ(t.step, step++);
      EXPECT_EQ(t.v, t.expert_v);
      EXPECT_EQ(t.omega, t.expert_omega);
      EXPECT_TRUE(t.command.empty());
    }
    // The last step of a successful episode sees the goal close by.
    EXPECT_TRUE(rows.back().goal.visible);
    EXPECT_LT(rows.back().goal.distance_m, 1.0);
  }
  std::ifstream in(path);
  std::string line;
  std::size_t lines = 0;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("episode,step,x,y,yaw_deg,", 0), 0u) << line;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, rows.size());

  EXPECT_THROW(StepTraceCsv("/nonexistent-dir/trace.csv"), Error);
}

// Blending: a driver whose chunks alternate between two constant speeds. Without blending the
// executed speed alternates too; ACT ensembling (m = 0: equal weights) executes the mean of the
// chunks covering each step; a bad blend name is a config error.
TEST(ClosedLoopBlend, EnsembleAveragesTheChunksCoveringAStep) {
  auto run = [](const std::string& blend) {
    ClosedLoopConfig cfg = expert_config();
    cfg.targets = {"medkit"};
    cfg.max_steps = 12;
    cfg.replan_every = 1;
    cfg.blend = blend;
    cfg.ensemble_m = 0.0;
    DriverFactory make = [](std::uint64_t) -> Driver {
      auto calls = std::make_shared<int>(0);
      return [calls](const sim::Env&, const Observation&) {
        const double v = (*calls)++ % 2 == 0 ? 0.0 : 0.2;
        DriverStep step;
        step.rows.assign(4, {v, 0.3});
        return step;
      };
    };
    std::vector<double> speeds;
    run_closed_loop_with(make, /*json=*/false, /*render_depth=*/false, cfg, {},
                         [&](const StepTrace& t) { speeds.push_back(t.v); });
    return speeds;
  };
  const std::vector<double> none = run("none"), ensemble = run("ensemble");
  ASSERT_EQ(none.size(), 12u);
  ASSERT_EQ(ensemble.size(), 12u);
  for (std::size_t i = 0; i < none.size(); ++i) EXPECT_DOUBLE_EQ(none[i], i % 2 == 0 ? 0.0 : 0.2);
  // From step 3 on, four chunks (two of each speed) cover every step.
  for (std::size_t i = 3; i < ensemble.size(); ++i) EXPECT_NEAR(ensemble[i], 0.1, 1e-12) << i;
  ClosedLoopConfig bad = expert_config();
  bad.blend = "average";
  EXPECT_THROW(bad.validate(), Error);
}

TEST(FailureClasses, EveryFailedEpisodeFallsInOneClass) {
  ClosedLoopConfig cfg;  // radius 0.6 m
  auto ep = [](bool success, bool stopped, bool wrong, int collisions, double dist) {
    EpisodeResult e;
    e.success = success;
    e.stopped = stopped;
    e.wrong_target = wrong;
    e.collisions = collisions;
    e.final_distance_m = dist;
    return e;
  };
  const std::vector<EpisodeResult> eps = {
      ep(true, true, false, 0, 0.5),    // success
      ep(false, false, false, 3, 2.0),  // timed out, collided
      ep(false, false, false, 0, 1.0),  // timed out
      ep(false, true, false, 0, 1.5),   // stopped far
      ep(false, true, false, 1, 0.5),   // stopped within the radius, not facing
      ep(false, true, true, 0, 3.0),    // wrong target
  };
  const FailureCounts f = classify_failures(eps, cfg);
  EXPECT_EQ(f.episodes, 6);
  EXPECT_EQ(f.failed, 5);
  EXPECT_EQ(f.timed_out, 2);
  EXPECT_EQ(f.timed_out_collided, 1);
  EXPECT_EQ(f.stopped_far, 1);
  EXPECT_EQ(f.stopped_not_facing, 1);
  EXPECT_EQ(f.wrong_target, 1);
  EXPECT_EQ(f.failed_with_collisions, 2);
  EXPECT_EQ(f.timed_out + f.stopped_far + f.stopped_not_facing + f.wrong_target, f.failed);
}

}  // namespace
}  // namespace vla::eval
