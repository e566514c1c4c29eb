#include "vla/runtime/tracing_source.h"

namespace vla::runtime {

TracingSource::TracingSource(std::shared_ptr<ActionSource> inner, EpisodeTrace& trace,
                             std::function<double()> clock, PathPredictor predict)
    : inner_(std::move(inner)),
      trace_(trace),
      clock_(std::move(clock)),
      predict_(std::move(predict)),
      json_commands_(inner_->info().json_commands) {}

ActionReply TracingSource::infer(const ActionRequest& request) {
  // The executor observes just before calling: the call's start stands for the observation's
  // time (a render earlier, a few milliseconds).
  const double observed = clock_();
  ActionReply reply = inner_->infer(request);
  if (json_commands_) {
    // A command's rows are its (distance, angle) signature, not actions over time: the trace
    // keeps its time and latency (the command itself is a tick event).
    ActionReply timing;
    timing.sequence = reply.sequence;
    timing.dt_s = reply.dt_s;
    timing.latency_s = reply.latency_s;
    trace_.record_chunk(timing, observed);
  } else {
    std::vector<std::array<double, 3>> path;
    if (predict_) {
      try {
        path = predict_(reply.actions, reply.dt_s);
      } catch (const std::exception&) {
        path.clear();  // a picture only: a chunk the robot cannot predict is still traced
      }
    }
    trace_.record_chunk(reply, observed, std::move(path));
  }
  return reply;
}

}  // namespace vla::runtime
