#include "vla/text/sentencepiece_plugin_loader.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "vla/core/error.h"

namespace vla::text {
namespace {

std::vector<std::string> candidate_paths() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("VLA_SENTENCEPIECE_PLUGIN"); env && *env) paths.push_back(env);
#ifdef VLA_SENTENCEPIECE_PLUGIN_PATH
  paths.push_back(VLA_SENTENCEPIECE_PLUGIN_PATH);
#endif
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) paths.push_back((exe.parent_path() / "libvla_sentencepiece.so").string());
  return paths;
}

template <class Fn>
void resolve(void* handle, const char* name, Fn& out, const std::string& path) {
  out = reinterpret_cast<Fn>(dlsym(handle, name));
  if (out == nullptr) {
    throw Error(ErrorCategory::kUnsupported,
                "SentencePiece plugin '" + path + "' lacks the symbol " + name);
  }
}

SentencePiecePlugin open_plugin() {
  std::string tried;
  for (const auto& path : candidate_paths()) {
    if (!std::filesystem::exists(path)) {
      tried += "\n  " + path + " (missing)";
      continue;
    }
    // RTLD_DEEPBIND: the plugin's libsentencepiece binds to its own protobuf copy first.
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_DEEPBIND);
    if (handle == nullptr) {
      tried += "\n  " + path + " (" + dlerror() + ")";
      continue;
    }
    SentencePiecePlugin plugin{};
    resolve(handle, "vla_spm_load", plugin.load, path);
    resolve(handle, "vla_spm_free", plugin.free, path);
    resolve(handle, "vla_spm_piece_size", plugin.piece_size, path);
    resolve(handle, "vla_spm_id_to_piece", plugin.id_to_piece, path);
    resolve(handle, "vla_spm_piece_kind", plugin.piece_kind, path);
    resolve(handle, "vla_spm_encode", plugin.encode, path);
    resolve(handle, "vla_spm_decode", plugin.decode, path);
    resolve(handle, "vla_spm_free_buffer", plugin.free_buffer, path);
    return plugin;  // never dlclose'd: tokenizers may live until exit
  }
  throw Error(ErrorCategory::kUnsupported,
              "cannot load the SentencePiece plugin libvla_sentencepiece.so; tried:" + tried +
                  "\nset VLA_SENTENCEPIECE_PLUGIN to its path");
}

}  // namespace

const SentencePiecePlugin& sentencepiece_plugin() {
  static std::once_flag once;
  static SentencePiecePlugin plugin;
  static std::string failure;
  std::call_once(once, [] {
    try {
      plugin = open_plugin();
    } catch (const Error& e) {
      failure = e.what();
    }
  });
  if (!failure.empty()) throw Error(ErrorCategory::kUnsupported, failure);
  return plugin;
}

}  // namespace vla::text
