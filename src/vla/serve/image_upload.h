// Decoding of client-uploaded images (REST /v1/act): PNG or JPEG, recognised by their magic
// bytes, size-checked from the header before any pixel is decompressed (a small file that
// claims 60000×60000 pixels is refused, not allocated), and converted to RGB (gray is
// replicated, alpha dropped) because every camera in libvla is RGB.
#pragma once

#include <string>
#include <string_view>

#include "vla/core/image.h"

namespace vla::serve {

struct ImageLimits {
  int max_width = 4096;
  int max_height = 4096;
};

// Throws vla::Error (invalid argument) naming `what` ("images.front") when the bytes are not a
// PNG or JPEG, are corrupt, or exceed the limits.
Image decode_uploaded_image(const std::string& bytes, std::string_view what,
                            const ImageLimits& limits = {});

}  // namespace vla::serve
