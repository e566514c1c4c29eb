// Image augmentation for training samples (torch-free; runs in the loader threads): a random
// shift by up to ±shift_px with edge pixels repeated (a crop of a padded image, same size out),
// then colour jitter — brightness, contrast, saturation — each a factor 1 + U(−a, a).
// Deterministic: the same Rng state gives the same bytes.
#pragma once

#include "vla/core/image.h"
#include "vla/core/rng.h"
#include "vla/train/data_config.h"

namespace vla::train {

Image augment_image(const Image& image, const AugmentConfig& config, Rng& rng);

}  // namespace vla::train
