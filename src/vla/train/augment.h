// Image augmentation for training samples (torch-free; runs in the loader threads): a random
// shift by up to ±shift_px with edge pixels repeated (a crop of a padded image, same size out),
// then colour jitter — brightness, contrast, saturation — each a factor 1 + U(−a, a).
// Deterministic: the same Rng state gives the same bytes. The mirror (AugmentConfig::hflip) is
// drawn by the loader, which also rewrites the example's target (ExampleSource::mirror).
#pragma once

#include "vla/core/image.h"
#include "vla/core/rng.h"
#include "vla/train/data_config.h"

namespace vla::train {

Image augment_image(const Image& image, const AugmentConfig& config, Rng& rng);

// The left-right mirror image (column x becomes width − 1 − x).
Image mirror_image(const Image& image);

}  // namespace vla::train
