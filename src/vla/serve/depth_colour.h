// Depth images (uint16 millimetres, 0 = no reading) as RGB pictures a person can read: near is
// warm, far is cool, over the frame's own range of valid readings; pixels without a reading are
// black. Used by `vla view` to show obs/front_depth next to the cameras.
#pragma once

#include <cstdint>
#include <vector>

#include "vla/core/image.h"

namespace vla::serve {

struct ColouredDepth {
  Image image;               // RGB, width × height
  std::uint16_t min_mm = 0;  // the valid range the colours span (0, 0 when no pixel is valid)
  std::uint16_t max_mm = 0;
};

// Throws vla::Error (invalid argument) when `depth_mm` is not width * height values.
ColouredDepth colour_map_depth(const std::vector<std::uint16_t>& depth_mm, int width, int height);

}  // namespace vla::serve
