// Metrics: counters and latency histograms rendered in the Prometheus text exposition format
// (version 0.0.4) for GET /metrics. Thread-safe (one mutex; updates are a few per request).
//
// Names follow Prometheus conventions: vla_<what>_<unit>, counters end in _total, durations are
// in seconds. Gauges that live elsewhere (the runtime's loop rate, jitter, interventions) are
// pulled at render time through a callback that returns a flat JSON object of numbers.
#pragma once

#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vla::serve {

class Metrics {
 public:
  Metrics();

  // counter{labels} += by. `labels` is the rendered label set, e.g.
  // R"(route="/v1/act",code="200")".
  void increment(const std::string& name, const std::string& labels = "", double by = 1.0);
  // Adds one observation (seconds) to histogram `name`{labels}.
  void observe(const std::string& name, const std::string& labels, double seconds);
  void set_help(const std::string& name, const std::string& help);

  // Extra gauges: a JSON object whose numeric (and boolean) leaves become
  // `<prefix>_<path_with_underscores>`; nested objects are flattened.
  using GaugeSource = std::function<nlohmann::json()>;
  void add_gauge_source(std::string prefix, GaugeSource source);

  std::string render() const;  // text/plain; version=0.0.4

  // Sum of one counter over all label sets (tests, status).
  double counter_total(const std::string& name) const;

 private:
  struct Histogram {
    std::vector<double> counts;  // per bucket (non-cumulative), +Inf last
    double sum = 0.0;
    double count = 0.0;
  };
  mutable std::mutex mutex_;
  std::vector<double> bounds_;  // histogram bucket upper bounds, seconds
  std::map<std::string, std::map<std::string, double>> counters_;
  std::map<std::string, std::map<std::string, Histogram>> histograms_;
  std::map<std::string, std::string> help_;
  std::vector<std::pair<std::string, GaugeSource>> gauge_sources_;
};

// A Prometheus-safe metric name fragment: [a-zA-Z0-9_], others become '_'.
std::string metric_name(std::string_view text);
// A label value with \, " and newlines escaped.
std::string label_value(std::string_view text);

}  // namespace vla::serve
