// Teleoperated recording on a ROS 2 robot: the recorder `vla serve --teleop --robot ros2` uses
// (SessionRecorder on the session's ticks, TeleopSource as the action source) over a Ros2Robot
// talking DDS to the nav simulator (SimBridge, what `vla ros2-sim` runs), in one process. A
// forward command moves the simulated base over the wire; the kept episode reads back from the
// HDF5 dataset with the typed instruction, the robot's states and forward twists that reached it.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "ros2_test_util.h"
#include "tests/support/temp_dir.h"
#include "vla/data/episode_dataset.h"
#include "vla/ros2/ros2_robot.h"
#include "vla/ros2/ros2_session.h"
#include "vla/ros2/sim_bridge.h"
#include "vla/runtime/session_recorder.h"
#include "vla/runtime/teleop_source.h"
#include "vla/sim/registry.h"

namespace vla::ros2 {
namespace {

using testing::eventually;

TEST(Ros2Teleop, RecordsWhatTheOperatorDroveOverDdsIntoTheEpisodeFormat) {
  const int domain = testing::claim_domain();
  SimBridgeConfig sim;
  sim.domain_id = domain;
  sim.camera_hz = 20;
  runtime::SimRobotConfig robot_config;
  robot_config.max_steps = 5000;
  SimBridge bridge(sim, sim::find_world("nav"), robot_config, 3, "medkit");
  bridge.start();

  runtime::RuntimeConfig config;
  config.world = "nav";
  config.frame_hz = 10;
  config.scheduler.blend = "none";
  config.executor.refresh_interval_s = 0.04;
  const sim::World& world = config.sim_world();
  runtime::TeleopConfig teleop;
  teleop.dt_s = 1.0 / config.executor.control_hz;
  auto source = std::make_shared<runtime::TeleopSource>(world, teleop);
  Ros2RobotConfig rc;
  rc.domain_id = domain;
  std::shared_ptr<runtime::Session> session = make_ros2_session(config, rc, source);
  ASSERT_TRUE(eventually([&] { return session->robot()->status().target == "medkit"; }, 20.0));

  const std::filesystem::path dir = vla::testing::fresh_path("ros2_teleop_record");
  runtime::RecorderSpec spec;
  spec.dir = dir;
  spec.env_args = {{"env_name", "nav"}, {"source", "ros2 teleop test"}};
  spec.action_interface = "twist";
  spec.action_dim = 2;
  auto recorder = std::make_shared<runtime::SessionRecorder>(spec);
  runtime::attach_recorder(*session, recorder);

  const std::string instruction = "drive forward over ros 2";
  const double x0 = bridge.robot().status().state[0], y0 = bridge.robot().status().state[1];
  session->set_instruction(instruction);
  recorder->start(instruction, 3, "medkit");
  // The operator holds "forward" for about 1.5 s, resending like the page does.
  for (int i = 0; i < 30; ++i) {
    source->command({0.3, 0.0});
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  source->release();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  recorder->stop();
  const int index = recorder->keep();
  session.reset();

  const runtime::RobotStatus end = bridge.robot().status();
  const double moved = std::hypot(end.state[0] - x0, end.state[1] - y0);
  EXPECT_GT(moved, 0.1) << "the simulated base did not move over DDS";

  const data::EpisodeReader reader(dir);
  ASSERT_EQ(reader.size(), 1);
  EXPECT_EQ(index, 0);
  const data::Episode e = reader.read(0);
  EXPECT_EQ(e.instruction, instruction);
  ASSERT_GT(e.num_samples(), 40u) << "1.8 s at 50 Hz";
  ASSERT_EQ(e.states.size(), e.num_samples());
  ASSERT_EQ(e.front.size(), e.num_samples());
  double max_v = 0.0;
  for (const auto& a : e.actions) {
    ASSERT_EQ(a.size(), 2u);
    EXPECT_LE(a[0], 0.3 + 1e-9) << "more than the operator asked";
    max_v = std::max(max_v, a[0]);
  }
  EXPECT_GT(max_v, 0.25) << "the forward command never reached the robot";
  // The recorded states are the robot's (odometry over DDS): they move forward too.
  const auto& s0 = e.states.front();
  const auto& s1 = e.states.back();
  EXPECT_GT(std::hypot(s1[0] - s0[0], s1[1] - s0[1]), 0.05);
}

}  // namespace
}  // namespace vla::ros2
