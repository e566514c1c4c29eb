// GifWriter: a small animated-GIF encoder (GIF89a, LZW) so that `vla sim` can write a clip
// anyone can open, with no video library. Colours go through one fixed 252-colour palette
// (6 × 7 × 6 levels of R, G, B) — coarse, but plenty for checking that a world looks right.
#pragma once

#include <filesystem>
#include <string>

#include "vla/core/image.h"

namespace vla::sim {

class GifWriter {
 public:
  // All frames must be width × height RGB. `delay_cs` is the time per frame in 1/100 s.
  GifWriter(int width, int height, int delay_cs);
  void add_frame(const Image& rgb);
  int frames() const { return frames_; }
  // The complete file; may be called once frames are added.
  std::string finish();
  // finish() + atomic write.
  void write(const std::filesystem::path& path);

 private:
  int width_, height_, delay_cs_;
  int frames_ = 0;
  std::string bytes_;
};

}  // namespace vla::sim
