// ProgressBar: rate, ETA and optional live fields for long loops (recording, training, eval).
//
// On a terminal it redraws one line in place; when stderr is not a TTY (CI logs, pipes) it prints
// a plain line at most every `plain_interval_s` seconds and at the end, so logs stay readable.
//
//   ProgressBar bar("train", total_steps);
//   for (...) { ...; bar.set_field("loss", loss); bar.advance(); }
//   bar.finish();
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <string>

namespace vla {

class ProgressBar {
 public:
  struct Options {
    std::FILE* stream = stderr;
    bool force_tty = false;          // draw in place even when the stream is not a TTY
    bool force_plain = false;        // periodic lines even on a TTY
    double plain_interval_s = 10.0;  // seconds between plain lines
    std::string unit = "it";
  };

  ProgressBar(std::string label, std::int64_t total);  // total <= 0: unknown length
  ProgressBar(std::string label, std::int64_t total, Options options);
  ~ProgressBar();  // finishes the line if finish() was not called
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void advance(std::int64_t n = 1);
  void set_field(const std::string& name, double value);
  void finish();

  // The text of the current status line, without control characters (tests, logs).
  std::string status_line() const;
  std::int64_t done() const { return done_; }

 private:
  using Clock = std::chrono::steady_clock;
  void draw(bool final_line);

  std::string label_;
  std::int64_t total_;
  Options options_;
  bool tty_;
  bool finished_ = false;
  std::int64_t done_ = 0;
  std::map<std::string, double> fields_;
  Clock::time_point start_ = Clock::now();
  // Empty until the first line is drawn: the first advance() always draws, whatever the steady
  // clock's epoch (it counts from boot, so a default time_point is "minutes ago" on a new machine).
  std::optional<Clock::time_point> last_draw_;
};

// "1h02m", "3m05s", "42s" — for ETAs and durations.
std::string format_duration(double seconds);

}  // namespace vla
