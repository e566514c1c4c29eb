#include "vla/train/data_config.h"

#include "vla/core/error.h"

namespace vla::train {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw_bad_config(message);
}

}  // namespace

void AugmentConfig::validate() const {
  require(shift_px >= 0 && shift_px <= 64, "data.augment.shift_px must be in [0, 64]");
  require(brightness >= 0 && brightness < 1, "data.augment.brightness must be in [0, 1)");
  require(contrast >= 0 && contrast < 1, "data.augment.contrast must be in [0, 1)");
  require(saturation >= 0 && saturation < 1, "data.augment.saturation must be in [0, 1)");
  require(hflip >= 0 && hflip <= 1, "data.augment.hflip must be in [0, 1]");
}

void DataSourceConfig::validate() const {}  // checked with its full key in TrainConfig

void DataConfig::validate() const {
  require(test_fraction >= 0 && test_fraction < 1, "data.test_fraction must be in [0, 1)");
  require(chunk_pad == "zero" || chunk_pad == "last",
          "data.chunk_pad must be zero or last (got '" + chunk_pad + "')");
  require(workers >= 1 && workers <= 64, "data.workers must be in [1, 64]");
  require(queue_depth >= 1, "data.queue_depth must be >= 1");
  require(val_batches >= 0, "data.val_batches must be >= 0");
}

}  // namespace vla::train
