// Observation: one time step of what a robot perceives. Lives in core (not policy) because the
// simulator, datasets, the runtime and policies all exchange it; it stays torch-free so that
// the simulator and the server never compile torch headers. Open to new modalities: add a field
// with a default, never repurpose one.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "vla/core/image.h"

namespace vla {

// Mono audio, float samples in [-1, 1].
struct AudioClip {
  int sample_rate_hz = 16000;
  std::vector<float> samples;
  bool empty() const { return samples.empty(); }
};

struct Observation {
  std::map<std::string, Image> images;  // camera name ("front", "overhead", "wrist") -> RGB HWC
  std::vector<double> state;            // proprioception, SI units and radians; layout per robot
  AudioClip audio;                      // last 1 s ring buffer (may be empty)
  std::string instruction;              // natural-language task, UTF-8
  double time_s = 0.0;                  // simulation or robot clock, seconds since reset
};

}  // namespace vla
