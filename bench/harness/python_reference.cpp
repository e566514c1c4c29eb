#include "harness/python_reference.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::bench {
namespace {

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

// Runs `command` through the shell; returns (exit status, stdout).
std::pair<int, std::string> shell(const std::string& command) {
  std::FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw Error(ErrorCategory::kIo, "cannot start: " + command);
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) out += buf.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace

std::string python_executable() {
  const char* env = std::getenv("VLA_PYTHON");
  if (env != nullptr && *env != 0) return env;
  // Debian's python3-torch lives in the system interpreter's dist-packages; a python3 earlier
  // on PATH (pyenv, a venv) would not see it.
  if (std::filesystem::exists("/usr/bin/python3")) return "/usr/bin/python3";
  return "python3";
}

std::string reference_script() {
  const char* env = std::getenv("VLA_REFERENCE_SCRIPT");
  if (env != nullptr && *env != 0) return env;
  return std::string(VLA_BENCH_SOURCE_DIR) + "/bench/reference/vla_reference.py";
}

bool python_has_torch(std::string* why) {
  auto [rc, out] =
      shell(quote(python_executable()) + " -c 'import torch; print(torch.__version__)' 2>&1");
  if (rc == 0) return true;
  if (why != nullptr) {
    *why = python_executable() + " cannot import torch (install Debian python3-torch; " +
           "scripts/setup does): " + out;
  }
  return false;
}

nlohmann::json run_python_reference(const ReferenceCase& rc, const ReferenceOptions& o) {
  const std::filesystem::path err = rc.inputs.parent_path() / "reference_stderr.txt";
  std::string cmd = quote(python_executable()) + " " + quote(reference_script()) + " --model " +
                    quote(rc.model_dir.string()) + " --inputs " + quote(rc.inputs.string()) +
                    " --threads " + std::to_string(o.threads) + " --iters " +
                    std::to_string(o.iters) + " --warmup " + std::to_string(o.warmup);
  if (o.train_batch > 0) {
    cmd += " --train-batch " + std::to_string(o.train_batch) + " --train-iters " +
           std::to_string(o.train_iters);
    if (!o.train_inputs.empty()) cmd += " --train-inputs " + quote(o.train_inputs);
  }
  // The reference must not oversubscribe either: same thread count for OpenMP and OpenBLAS.
  const std::string env = "OMP_NUM_THREADS=" + std::to_string(o.threads) +
                          " OPENBLAS_NUM_THREADS=" + std::to_string(o.threads) + " ";
  auto [status, out] = shell(env + cmd + " 2>" + quote(err.string()));
  std::string stderr_text;
  if (std::filesystem::exists(err)) stderr_text = read_file(err);
  if (status != 0) {
    throw Error(ErrorCategory::kIo, "the Python reference failed (exit " + std::to_string(status) +
                                        "): " + cmd + "\n" + stderr_text);
  }
  const auto last =
      out.find_last_of('{') == std::string::npos ? std::string::npos : out.rfind("\n{");
  const std::string line = last == std::string::npos ? out : out.substr(last + 1);
  try {
    return nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCategory::kIo, "the Python reference printed no JSON (" +
                                        std::string(e.what()) + "): " + out + stderr_text);
  }
}

}  // namespace vla::bench
