// A small espeak-ng speech bank (audio/speech_bank.h) for the suites that play speech: three
// utterances built once per test process into the suite's temp dir. Callers skip when espeak-ng
// is not installed (speech_bank_available()).
#pragma once

#include <string>

#include "tests/support/temp_dir.h"
#include "vla/audio/speech_bank.h"

namespace vla::testing {

inline bool speech_bank_available() {
  return audio::espeak_available();
}

// `name` must be unique in the calling suite (ctest runs each case in its own process).
inline std::string small_speech_bank(const std::string& name = "speech_bank") {
  const std::string dir = fresh_dir(name).string();
  audio::build_speech_bank(dir, 3, 17);
  return dir;
}

}  // namespace vla::testing
