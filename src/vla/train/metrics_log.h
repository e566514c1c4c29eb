// metrics.jsonl: one JSON object per line, appended and flushed as training goes, so a crash
// loses at most the line being written. Training lines carry step, stage, loss, lr, grad_norm
// and examples_per_s (data-parallel runs also comm_share: of rank 0's time in the window's
// optimizer steps, the share it spent blocked in collectives); validation lines step, stage and
// val_loss (and val_aux_error, per auxiliary target). On resume the lines after the
// checkpoint's step are dropped (that part of the run is redone), so the file always describes
// one consistent run. Also renders loss.png (train + validation loss) and lr.png.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace vla::train {

struct MetricsRecord {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  std::int64_t step = 0;
  std::string stage;
  double loss = kNone, val_loss = kNone, lr = kNone, grad_norm = kNone, examples_per_s = kNone;
  double comm_share = kNone;
  // Validation lines of policies with auxiliary targets: the readout's mean absolute error per
  // target, in the targets' units (TrainingRun::aux_validation_error); empty otherwise.
  std::vector<double> val_aux_error;
};

class MetricsLog {
 public:
  // keep_through_step < 0: a fresh run (the file is emptied); else lines with a larger step are
  // dropped (resume).
  MetricsLog(std::filesystem::path path, std::int64_t keep_through_step);
  void append(const MetricsRecord& record);
  const std::vector<MetricsRecord>& records() const { return records_; }
  // loss.png and lr.png into `dir` (atomic PNG writes).
  void write_plots(const std::filesystem::path& dir) const;

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::vector<MetricsRecord> records_;
};

}  // namespace vla::train
