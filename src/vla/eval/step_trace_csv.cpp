#include "vla/eval/step_trace_csv.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "vla/core/error.h"
#include "vla/data/csv.h"

namespace vla::eval {
namespace {

double degrees(double rad) {
  return rad * 180.0 / std::numbers::pi;
}

}  // namespace

StepTraceCsv::StepTraceCsv(const std::string& path) : path_(path), out_(path, std::ios::trunc) {
  if (!out_) throw Error(ErrorCategory::kIo, "trace: cannot create " + path);
  out_ << "episode,step,x,y,yaw_deg,goal_visible,goal_distance_m,goal_bearing_deg,v,omega,"
          "expert_v,expert_omega,command,expert_command,collision\n";
}

void StepTraceCsv::write(const StepTrace& t) {
  char buf[320];
  std::snprintf(buf, sizeof buf, "%d,%d,%.4f,%.4f,%.2f,%d,%.4f,%.2f,%.5f,%.5f,%.5f,%.5f,",
                t.episode, t.step, t.pose.x, t.pose.y, degrees(t.pose.yaw), t.goal.visible ? 1 : 0,
                t.goal.distance_m, degrees(t.goal.bearing_rad), t.v, t.omega, t.expert_v,
                t.expert_omega);
  out_ << buf << data::csv_escape(t.command) << ',' << data::csv_escape(t.expert_command) << ','
       << (t.collision ? 1 : 0) << '\n';
  out_.flush();  // rows survive an interrupted run
  if (!out_) throw Error(ErrorCategory::kIo, "trace: cannot write " + path_);
}

}  // namespace vla::eval
