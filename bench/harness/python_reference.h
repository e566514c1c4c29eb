// Runs the PyTorch-eager reference (bench/reference/vla_reference.py) as a subprocess on a
// ReferenceCase and returns the JSON report it prints (actions, max_abs_diff, kv_max_abs_diff,
// and with iters > 0 its own act/prefix timings; with train_batch > 0 a training-step timing, and
// with train_inputs the loss on that batch and its difference from libvla's).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "harness/reference_case.h"

namespace vla::bench {

struct ReferenceOptions {
  int threads = 1;  // torch.set_num_threads in the reference: match the C++ side
  int iters = 0;    // timed act() calls; 0 = parity only
  int warmup = 3;
  int train_batch = 0, train_iters = 0;  // > 0: also time the training step (flow, token)
  std::string train_inputs;  // write_train_case() file: its batch, and the token loss parity
};

// The interpreter ($VLA_PYTHON, else /usr/bin/python3 where it exists, else python3) and the script
// ($VLA_REFERENCE_SCRIPT or the source tree's bench/reference/vla_reference.py).
std::string python_executable();
std::string reference_script();

// True when the interpreter imports torch; otherwise false with the reason in *why.
bool python_has_torch(std::string* why = nullptr);

// Throws vla::Error (kIo) with the reference's stderr when it fails or prints no JSON.
nlohmann::json run_python_reference(const ReferenceCase& reference_case,
                                    const ReferenceOptions& options);

}  // namespace vla::bench
