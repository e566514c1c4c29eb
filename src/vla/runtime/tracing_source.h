// TracingSource: an ActionSource that passes every call to another one and records each reply
// (its rows, the observation's time, the inference latency) in an EpisodeTrace. The session
// wraps its source in one, so the trace sees every chunk the policy predicted — accepted by the
// scheduler or not — without the executor knowing about traces.
#pragma once

#include <functional>
#include <memory>

#include "vla/runtime/action_source.h"
#include "vla/runtime/episode_trace.h"

namespace vla::runtime {

class TracingSource : public ActionSource {
 public:
  // Where the robot would go under a chunk's rows (Robot::predicted_path), or empty.
  using PathPredictor = std::function<std::vector<std::array<double, 3>>(
      const std::vector<std::vector<double>>& rows, double dt_s)>;
  // `clock`: the executor's clock (the trace's times are on it); `trace` outlives this source;
  // `predict` (optional) fills each chunk's path.
  TracingSource(std::shared_ptr<ActionSource> inner, EpisodeTrace& trace,
                std::function<double()> clock, PathPredictor predict = {});
  ActionSourceInfo info() const override { return inner_->info(); }
  ActionReply infer(const ActionRequest& request) override;

 private:
  std::shared_ptr<ActionSource> inner_;
  EpisodeTrace& trace_;
  std::function<double()> clock_;
  PathPredictor predict_;
  bool json_commands_;
};

}  // namespace vla::runtime
