#include "vla/collect/resumable_recording.h"

#include "vla/collect/recording_settings.h"
#include "vla/core/error.h"
#include "vla/core/rng.h"

namespace vla::collect {

int record_resumable(const std::filesystem::path& dir, const nlohmann::json& env_args,
                     const ResumableRecording& recording) {
  if (recording.names.empty()) throw_invalid_argument("recorder: no task names to record");
  std::error_code ec;  // a folder we may not look into says so below, when it is opened
  if (std::filesystem::exists(dir / data::kEpisodeIndexName, ec)) {
    check_same_settings(dir, data::EpisodeReader(dir).env_args(), env_args,
                        recording.absent_settings);
  }
  data::EpisodeWriter writer(dir, env_args);
  for (int i = writer.num_episodes(); i < recording.episodes; ++i) {
    EpisodeSlot slot;
    slot.index = i;
    slot.seed = mix_seed(recording.seed, static_cast<std::uint64_t>(i));
    slot.task = recording.names[static_cast<std::size_t>(i) % recording.names.size()];
    const data::Episode e = recording.run(slot);
    writer.append(e);
    if (recording.on_episode) recording.on_episode(i, e);
  }
  return writer.num_episodes();
}

}  // namespace vla::collect
