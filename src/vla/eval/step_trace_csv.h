// A closed-loop step trace as CSV (`vla eval --trace FILE`): one row per env step, written as
// the episodes run so a long evaluation can be inspected (or plotted) while it goes on.
//
// Columns: episode, step, x, y, yaw_deg, goal_visible, goal_distance_m, goal_bearing_deg, v,
// omega, expert_v, expert_omega, command, expert_command, collision. Twist runs leave the two
// command columns empty; JSON runs leave the four twist columns at 0.
#pragma once

#include <fstream>
#include <string>

#include "vla/eval/closed_loop.h"

namespace vla::eval {

class StepTraceCsv {
 public:
  // Creates (truncates) `path` and writes the header; throws kIo naming the path on failure.
  explicit StepTraceCsv(const std::string& path);
  void write(const StepTrace& t);  // throws kIo when the write fails (disk full)

 private:
  std::string path_;
  std::ofstream out_;
};

}  // namespace vla::eval
