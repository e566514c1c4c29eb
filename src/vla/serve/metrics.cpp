#include "vla/serve/metrics.h"

#include <cmath>
#include <sstream>

#include "vla/core/log.h"

namespace vla::serve {

std::string metric_name(std::string_view text) {
  std::string out;
  for (char c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    out += ok ? c : '_';
  }
  return out;
}

std::string label_value(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '\\' || c == '"') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

Metrics::Metrics()
    // 1 ms … 10 s: covers a tiny CPU policy (ms) up to a large one on a loaded machine.
    : bounds_{0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0} {}

void Metrics::increment(const std::string& name, const std::string& labels, double by) {
  std::lock_guard lock(mutex_);
  counters_[name][labels] += by;
}

void Metrics::observe(const std::string& name, const std::string& labels, double seconds) {
  std::lock_guard lock(mutex_);
  Histogram& h = histograms_[name][labels];
  if (h.counts.empty()) h.counts.assign(bounds_.size() + 1, 0.0);
  std::size_t i = 0;
  while (i < bounds_.size() && seconds > bounds_[i]) ++i;
  h.counts[i] += 1.0;
  h.sum += seconds;
  h.count += 1.0;
}

void Metrics::set_help(const std::string& name, const std::string& help) {
  std::lock_guard lock(mutex_);
  help_[name] = help;
}

void Metrics::add_gauge_source(std::string prefix, GaugeSource source) {
  std::lock_guard lock(mutex_);
  gauge_sources_.emplace_back(std::move(prefix), std::move(source));
}

double Metrics::counter_total(const std::string& name) const {
  std::lock_guard lock(mutex_);
  double total = 0.0;
  if (auto it = counters_.find(name); it != counters_.end()) {
    for (const auto& [labels, value] : it->second) total += value;
  }
  return total;
}

namespace {

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

std::string with_labels(const std::string& name, const std::string& labels) {
  return labels.empty() ? name : name + "{" + labels + "}";
}

void flatten_gauges(const std::string& name, const nlohmann::json& j,
                    std::map<std::string, double>& out) {
  if (j.is_object()) {
    for (const auto& [key, value] : j.items())
      flatten_gauges(name + "_" + metric_name(key), value, out);
  } else if (j.is_boolean()) {
    out[name] = j.get<bool>() ? 1.0 : 0.0;
  } else if (j.is_number()) {
    out[name] = j.get<double>();
  }
}

}  // namespace

std::string Metrics::render() const {
  std::vector<std::pair<std::string, GaugeSource>> sources;
  std::ostringstream out;
  {
    std::lock_guard lock(mutex_);
    sources = gauge_sources_;
    auto help = [&](const std::string& name, const char* type) {
      if (auto it = help_.find(name); it != help_.end()) {
        out << "# HELP " << name << " " << it->second << "\n";
      }
      out << "# TYPE " << name << " " << type << "\n";
    };
    for (const auto& [name, series] : counters_) {
      help(name, "counter");
      for (const auto& [labels, value] : series) {
        out << with_labels(name, labels) << " " << number(value) << "\n";
      }
    }
    for (const auto& [name, series] : histograms_) {
      help(name, "histogram");
      for (const auto& [labels, h] : series) {
        const std::string sep = labels.empty() ? "" : ",";
        double cumulative = 0.0;
        for (std::size_t i = 0; i <= bounds_.size(); ++i) {
          cumulative += h.counts[i];
          const std::string le = i < bounds_.size() ? number(bounds_[i]) : "+Inf";
          out << name << "_bucket{" << labels << sep << "le=\"" << le << "\"} "
              << number(cumulative) << "\n";
        }
        out << with_labels(name + "_sum", labels) << " " << number(h.sum) << "\n";
        out << with_labels(name + "_count", labels) << " " << number(h.count) << "\n";
      }
    }
  }
  // Sources are called without the lock: they may take other locks (the runtime's).
  for (const auto& [prefix, source] : sources) {
    std::map<std::string, double> gauges;
    try {
      flatten_gauges(prefix, source(), gauges);
    } catch (const std::exception& e) {
      log::warn("serve: metrics source {} failed: {}", prefix, e.what());
    }
    for (const auto& [name, value] : gauges) {
      out << "# TYPE " << name << " gauge\n" << name << " " << number(value) << "\n";
    }
  }
  return out.str();
}

}  // namespace vla::serve
