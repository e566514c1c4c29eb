#include "vla/train/data_config.h"

#include "vla/core/error.h"

namespace vla::train {
namespace {

void require_data_config(bool ok, const std::string& message) {
  if (!ok) throw_bad_config(message);
}

}  // namespace

void AugmentConfig::validate() const {
  require_data_config(shift_px >= 0 && shift_px <= 64, "data.augment.shift_px must be in [0, 64]");
  require_data_config(brightness >= 0 && brightness < 1,
                      "data.augment.brightness must be in [0, 1)");
  require_data_config(contrast >= 0 && contrast < 1, "data.augment.contrast must be in [0, 1)");
  require_data_config(saturation >= 0 && saturation < 1,
                      "data.augment.saturation must be in [0, 1)");
  require_data_config(hflip >= 0 && hflip <= 1, "data.augment.hflip must be in [0, 1]");
}

void DataSourceConfig::validate() const {}  // checked with its full key in TrainConfig

void DataConfig::validate() const {
  require_data_config(test_fraction >= 0 && test_fraction < 1,
                      "data.test_fraction must be in [0, 1)");
  require_data_config(chunk_pad == "zero" || chunk_pad == "last",
                      "data.chunk_pad must be zero or last (got '" + chunk_pad + "')");
  require_data_config(workers >= 1 && workers <= 64, "data.workers must be in [1, 64]");
  require_data_config(queue_depth >= 1, "data.queue_depth must be >= 1");
  require_data_config(val_batches >= 0, "data.val_batches must be >= 0");
}

}  // namespace vla::train
