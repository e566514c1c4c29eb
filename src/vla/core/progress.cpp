#include "vla/core/progress.h"

#include <unistd.h>

#include <cmath>
#include <sstream>

namespace vla {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto total = static_cast<long long>(std::llround(seconds));
  char buffer[32];
  if (total >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%lldh%02lldm", total / 3600, (total % 3600) / 60);
  } else if (total >= 60) {
    std::snprintf(buffer, sizeof buffer, "%lldm%02llds", total / 60, total % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%llds", total);
  }
  return buffer;
}

ProgressBar::ProgressBar(std::string label, std::int64_t total)
    : ProgressBar(std::move(label), total, Options{}) {}

ProgressBar::ProgressBar(std::string label, std::int64_t total, Options options)
    : label_(std::move(label)), total_(total), options_(std::move(options)) {
  tty_ = !options_.force_plain && (options_.force_tty || ::isatty(::fileno(options_.stream)) == 1);
}

ProgressBar::~ProgressBar() {
  if (!finished_) finish();
}

void ProgressBar::advance(std::int64_t n) {
  done_ += n;
  if (!last_draw_) {
    draw(false);
    return;
  }
  const double since_draw = std::chrono::duration<double>(Clock::now() - *last_draw_).count();
  // A TTY redraws at most ~10 times per second; plain output at the configured interval.
  const double interval = tty_ ? 0.1 : options_.plain_interval_s;
  if (since_draw >= interval) draw(false);
}

void ProgressBar::set_field(const std::string& name, double value) {
  fields_[name] = value;
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  draw(true);
}

std::string ProgressBar::status_line() const {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
  std::ostringstream line;
  line << label_ << " ";
  if (total_ > 0) {
    const double fraction = std::min(1.0, static_cast<double>(done_) / static_cast<double>(total_));
    constexpr int kWidth = 24;
    const int filled = static_cast<int>(fraction * kWidth);
    line << "[" << std::string(filled, '#') << std::string(kWidth - filled, '.') << "] ";
    line << done_ << "/" << total_ << " " << static_cast<int>(fraction * 100) << "%";
  } else {
    line << done_;
  }
  char rate_text[32];
  std::snprintf(rate_text, sizeof rate_text, " %.2f %s/s", rate, options_.unit.c_str());
  line << rate_text;
  if (total_ > 0 && rate > 0 && done_ < total_) {
    line << " eta " << format_duration(static_cast<double>(total_ - done_) / rate);
  } else {
    line << " elapsed " << format_duration(elapsed);
  }
  for (const auto& [name, value] : fields_) {
    char field[64];
    std::snprintf(field, sizeof field, " %s=%.4g", name.c_str(), value);
    line << field;
  }
  return line.str();
}

void ProgressBar::draw(bool final_line) {
  last_draw_ = Clock::now();
  const std::string line = status_line();
  if (tty_) {
    // \r returns to column 0; \033[K clears what a longer previous line left behind.
    std::fprintf(options_.stream, "\r%s\033[K%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(options_.stream, "%s\n", line.c_str());
  }
  std::fflush(options_.stream);
}

}  // namespace vla
