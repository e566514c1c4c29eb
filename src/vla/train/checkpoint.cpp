#include "vla/train/checkpoint.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::train {
namespace fs = std::filesystem;

namespace {

std::string step_name(std::int64_t step) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "step_%06lld", static_cast<long long>(step));
  return buf;
}

}  // namespace

fs::path write_checkpoint(const fs::path& out_dir,
                          const std::function<void(const fs::path&)>& save_policy,
                          const TrainerState& s, const safetensors::NamedTensors& tensors,
                          int keep) {
  const fs::path root = out_dir / kCheckpointDir;
  const std::string name = step_name(s.step);
  const fs::path tmp = root / ("." + name + ".tmp");
  const fs::path final_dir = root / name;
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  // A failed write (a full disk) must leave `latest` and its checkpoint as they were, and give
  // the space of the partial one back so that the run can go on once space is freed.
  try {
    save_policy(tmp);
    nlohmann::json j = {{"format", "libvla-trainer-state"},
                        {"format_version", kTrainerStateVersion},
                        {"step", s.step},
                        {"stage", s.stage},
                        {"stage_name", s.stage_name},
                        {"stage_step", s.stage_step},
                        {"cursor", s.cursor},
                        {"optimizer_steps", s.optimizer_steps},
                        {"trainable", s.trainable},
                        {"world_size", s.world_size}};
    write_file_atomic(tmp / "trainer_state.json", j.dump(2) + "\n");
    safetensors::save(tmp / "trainer_state.safetensors", tensors,
                      {{"format", "libvla-trainer-state"}});
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(tmp, ignored);
    throw;
  }
  fs::remove_all(final_dir);  // a re-run of the same step after a resume
  fs::rename(tmp, final_dir);
  write_file_atomic(root / kLatestName, name + "\n");
  // Prune: step_ names sort by step (zero-padded).
  std::vector<fs::path> steps;
  for (const auto& e : fs::directory_iterator(root)) {
    const std::string n = e.path().filename().string();
    if (e.is_directory() && n.rfind("step_", 0) == 0) steps.push_back(e.path());
  }
  std::sort(steps.begin(), steps.end());
  const auto excess = static_cast<std::ptrdiff_t>(steps.size()) - keep;
  for (std::ptrdiff_t i = 0; i < excess; ++i) {
    if (steps[static_cast<std::size_t>(i)] != final_dir) fs::remove_all(steps[i]);
  }
  return final_dir;
}

bool has_checkpoint(const fs::path& out_dir) {
  return fs::exists(out_dir / kCheckpointDir / kLatestName);
}

fs::path latest_checkpoint(const fs::path& out_dir) {
  const fs::path pointer = out_dir / kCheckpointDir / kLatestName;
  if (!fs::exists(pointer)) {
    throw_io("no checkpoint to resume from: " + pointer.string() + " does not exist");
  }
  std::string name = read_file(pointer);
  while (!name.empty() && (name.back() == '\n' || name.back() == '\r' || name.back() == ' ')) {
    name.pop_back();
  }
  const fs::path dir = out_dir / kCheckpointDir / name;
  if (name.empty() || !fs::is_directory(dir)) {
    throw_bad_file(pointer.string() + " names '" + name + "', which is not a checkpoint directory");
  }
  return dir;
}

LoadedTrainerState read_trainer_state(const fs::path& dir) {
  const fs::path file = dir / "trainer_state.json";
  LoadedTrainerState out;
  try {
    const auto j = nlohmann::json::parse(read_file(file));
    if (j.value("format", "") != "libvla-trainer-state") {
      throw_bad_file(file.string() + ": not a libvla trainer state");
    }
    if (j.at("format_version").get<int>() > kTrainerStateVersion) {
      throw_bad_file(file.string() + ": format_version is newer than this build reads");
    }
    auto& s = out.state;
    s.step = j.at("step").get<std::int64_t>();
    s.stage = j.at("stage").get<std::int64_t>();
    s.stage_name = j.at("stage_name").get<std::string>();
    s.stage_step = j.at("stage_step").get<std::int64_t>();
    s.cursor = j.at("cursor").get<std::int64_t>();
    s.optimizer_steps = j.at("optimizer_steps").get<std::int64_t>();
    s.trainable = j.at("trainable").get<std::vector<std::string>>();
    s.world_size = j.value("world_size", 1);
  } catch (const nlohmann::json::exception& e) {
    throw_bad_file(file.string() + ": " + e.what());
  }
  out.tensors = safetensors::load(dir / "trainer_state.safetensors");
  // The map views the file; copy so the checkpoint can be pruned while we train on.
  for (auto& [name, t] : out.tensors) t = t.clone();
  return out;
}

}  // namespace vla::train
