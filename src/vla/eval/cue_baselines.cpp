#include "vla/eval/cue_baselines.h"

#include "vla/core/error.h"

#if VLA_EVAL_HAS_AUDIO
#include "vla/audio/bell_detector.h"
#endif

namespace vla::eval {

CueGate bell_detector_gate() {
#if VLA_EVAL_HAS_AUDIO
  return [](const Observation& obs) { return audio::detect_bell(obs.audio).rang; };
#else
  throw Error(ErrorCategory::kUnsupported,
              "the bell detector baseline needs vla_audio (configure VLA_MODULES with audio)");
#endif
}

SuiteResult run_suite_bell_detector(const SuiteEvalConfig& config,
                                    const SuiteProgress& on_episode) {
  return run_suite_gated_expert(bell_detector_gate(), kBellDetectorPolicy, config, on_episode);
}

}  // namespace vla::eval
