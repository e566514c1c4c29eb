#include "vla/train/metrics_log.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/plot.h"
#include "vla/train/jsonl_resume.h"

namespace vla::train {
namespace {

nlohmann::json to_json(const MetricsRecord& r) {
  nlohmann::json j = {{"step", r.step}, {"stage", r.stage}};
  auto put = [&j](const char* key, double v) {
    if (std::isfinite(v)) j[key] = v;
  };
  put("loss", r.loss);
  put("val_loss", r.val_loss);
  put("lr", r.lr);
  put("grad_norm", r.grad_norm);
  put("examples_per_s", r.examples_per_s);
  put("comm_share", r.comm_share);
  if (!r.val_aux_error.empty()) j["val_aux_error"] = r.val_aux_error;
  return j;
}

MetricsRecord from_json(const nlohmann::json& j) {
  MetricsRecord r;
  r.step = j.at("step").get<std::int64_t>();
  r.stage = j.value("stage", "");
  auto get = [&j](const char* key) {
    return j.contains(key) ? j.at(key).get<double>() : MetricsRecord::kNone;
  };
  r.loss = get("loss");
  r.val_loss = get("val_loss");
  r.lr = get("lr");
  r.grad_norm = get("grad_norm");
  r.examples_per_s = get("examples_per_s");
  r.comm_share = get("comm_share");
  if (j.contains("val_aux_error"))
    r.val_aux_error = j.at("val_aux_error").get<std::vector<double>>();
  return r;
}

}  // namespace

MetricsLog::MetricsLog(std::filesystem::path path, std::int64_t keep_through_step)
    : path_(std::move(path)) {
  if (keep_through_step >= 0) {
    rewrite_kept_jsonl(path_, "step", keep_through_step,
                       [&](const nlohmann::json& j) { records_.push_back(from_json(j)); });
  } else {
    write_file_atomic(path_, "");
  }
  out_.open(path_, std::ios::app);
  if (!out_) throw_io("cannot append to " + path_.string());
}

void MetricsLog::append(const MetricsRecord& record) {
  records_.push_back(record);
  out_ << to_json(record).dump() << "\n";
  out_.flush();
}

void MetricsLog::write_plots(const std::filesystem::path& dir) const {
  plot::Series train{"train loss", {}, {}}, val{"validation loss", {}, {}}, lr{"lr", {}, {}};
  bool positive = true;
  for (const auto& r : records_) {
    if (std::isfinite(r.loss)) {
      train.x.push_back(static_cast<double>(r.step));
      train.y.push_back(r.loss);
      positive = positive && r.loss > 0;
    }
    if (std::isfinite(r.val_loss)) {
      val.x.push_back(static_cast<double>(r.step));
      val.y.push_back(r.val_loss);
      positive = positive && r.val_loss > 0;
    }
    if (std::isfinite(r.lr)) {
      lr.x.push_back(static_cast<double>(r.step));
      lr.y.push_back(r.lr);
    }
  }
  plot::LineChart loss_chart{
      "training and validation loss", "step", "loss", {train, val}, positive && !train.y.empty()};
  write_png(dir / "loss.png", plot::render_line_chart(loss_chart));
  plot::LineChart lr_chart{"learning rate", "step", "lr", {lr}, false};
  write_png(dir / "lr.png", plot::render_line_chart(lr_chart));
}

}  // namespace vla::train
