#include "vla/train/rl/ppo_checkpoint.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::train::rl {
namespace fs = std::filesystem;
namespace {

constexpr const char* kPpoCheckpointFormat = "vla-ppo-1";

fs::path checkpoint_folder(const fs::path& out_dir) {
  return out_dir / "checkpoints";
}

std::string iteration_file_name(std::int64_t iteration) {
  char name[64];
  std::snprintf(name, sizeof(name), "iter_%06lld.safetensors", static_cast<long long>(iteration));
  return name;
}

// Removes all but the newest `keep` iter_*.safetensors (names sort by iteration: zero-padded).
void prune_checkpoints(const fs::path& folder, int keep) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with("iter_") && name.ends_with(".safetensors")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (std::size_t i = 0; i + static_cast<std::size_t>(keep) < files.size(); ++i) {
    fs::remove(files[i]);
  }
}

std::int64_t metadata_int(const std::map<std::string, std::string>& meta, const std::string& key,
                          const fs::path& path) {
  const auto it = meta.find(key);
  if (it == meta.end()) throw_bad_file(path.string() + ": metadata '" + key + "' is missing");
  try {
    return std::stoll(it->second);
  } catch (const std::exception&) {
    throw_bad_file(path.string() + ": metadata '" + key + "' is not an integer: " + it->second);
  }
}

}  // namespace

fs::path write_ppo_checkpoint(const fs::path& out_dir, const PpoProgress& p,
                              const safetensors::NamedTensors& tensors, int keep) {
  const fs::path folder = checkpoint_folder(out_dir);
  fs::create_directories(folder);
  char lr[32];
  std::snprintf(lr, sizeof(lr), "%.17g", p.lr);  // round-trips the double exactly
  const std::map<std::string, std::string> meta = {
      {"format", kPpoCheckpointFormat},
      {"iteration", std::to_string(p.iteration)},
      {"step", std::to_string(p.step)},
      {"lr", lr},
      {"phase", std::to_string(p.phase)},
      {"optimizer_steps", std::to_string(p.optimizer_steps)},
      {"episodes_finished", std::to_string(p.episodes_finished)}};
  const std::string name = iteration_file_name(p.iteration);
  safetensors::save(folder / name, tensors, meta);
  write_file_atomic(folder / "latest", name + "\n");
  prune_checkpoints(folder, keep);
  return folder / name;
}

std::optional<PpoCheckpoint> read_latest_ppo_checkpoint(const fs::path& out_dir) {
  const fs::path latest = checkpoint_folder(out_dir) / "latest";
  if (!fs::exists(latest)) return std::nullopt;
  std::string name = read_file(latest);
  while (!name.empty() && (name.back() == '\n' || name.back() == ' ')) name.pop_back();
  PpoCheckpoint c;
  c.path = checkpoint_folder(out_dir) / name;
  const safetensors::File file = safetensors::File::open(c.path);
  const auto& meta = file.metadata();
  const auto format = meta.find("format");
  if (format == meta.end() || format->second != kPpoCheckpointFormat) {
    throw_bad_file(c.path.string() + ": not a PPO checkpoint (metadata format is not '" +
                   kPpoCheckpointFormat + "')");
  }
  c.progress.iteration = metadata_int(meta, "iteration", c.path);
  c.progress.step = metadata_int(meta, "step", c.path);
  c.progress.phase = static_cast<int>(metadata_int(meta, "phase", c.path));
  c.progress.optimizer_steps = metadata_int(meta, "optimizer_steps", c.path);
  c.progress.episodes_finished = metadata_int(meta, "episodes_finished", c.path);
  const auto lr = meta.find("lr");
  if (lr == meta.end()) throw_bad_file(c.path.string() + ": metadata 'lr' is missing");
  c.progress.lr = std::strtod(lr->second.c_str(), nullptr);
  for (const auto& [tensor_name, view] : file.tensors()) {
    c.tensors[tensor_name] = safetensors::to_tensor(file, tensor_name).clone();
  }
  return c;
}

}  // namespace vla::train::rl
