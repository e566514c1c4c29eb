#include "vla/data/episode_summary.h"

#include <hdf5.h>

#include "vla/core/error.h"
#include "vla/data/episode_dataset.h"
#include "vla/data/hdf5_handles.h"

namespace vla::data {
namespace fs = std::filesystem;
namespace {

using hdf5::H5;
using hdf5::link_names;
using hdf5::read_scalar_attr;
using hdf5::read_string_attr;

std::vector<hsize_t> dims_of(hid_t group, const char* name) {
  H5 set(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose, name);
  return hdf5::dataset_dims(set);
}

bool has_link(hid_t group, const char* name) {
  return H5Lexists(group, name, H5P_DEFAULT) > 0;
}

EpisodeSummary summarize(hid_t file, int index) {
  EpisodeSummary s;
  s.index = index;
  const std::string where = "/data/demo_" + std::to_string(index);
  H5 demo(H5Gopen2(file, where.c_str(), H5P_DEFAULT), H5Gclose, where);
  s.instruction = read_string_attr(demo, "instruction");
  s.target = read_string_attr(demo, "target");
  s.action_interface = read_string_attr(demo, "action_interface");
  s.seed = read_scalar_attr<std::uint64_t>(demo, "seed", H5T_NATIVE_UINT64);
  s.success = read_scalar_attr<std::uint8_t>(demo, "success", H5T_NATIVE_UINT8) != 0;
  s.has_annotations = H5Aexists(demo, "annotations") > 0;
  s.has_metadata = H5Aexists(demo, "metadata") > 0;
  const auto actions = dims_of(demo, "actions");
  if (actions.empty()) throw_bad_file(where + "/actions has no rows");
  s.length = actions[0];
  if (has_link(demo, "audio")) {
    const auto audio = dims_of(demo, "audio");
    s.audio_samples = audio.empty() ? 0 : audio[0];
  }
  H5 obs(H5Gopen2(demo, "obs", H5P_DEFAULT), H5Gclose, where + "/obs");
  s.has_depth = has_link(obs, "front_depth");
  if (has_link(obs, "front")) s.cameras.push_back("front");
  for (const std::string& name : link_names(obs)) {
    if (name == "front" || name == "front_depth" || name == "state") continue;
    const auto d = dims_of(obs, name.c_str());
    if (d.size() == 4 && d[3] == 3) s.cameras.push_back(name);
  }
  return s;
}

}  // namespace

std::vector<EpisodeSummary> read_episode_summaries(const fs::path& dir) {
  const fs::path index_path = dir / kEpisodeIndexName;
  H5 file(hdf5::open_for_reading(index_path), H5Fclose, index_path.string());
  H5 data(H5Gopen2(file, "/data", H5P_DEFAULT), H5Gclose, index_path.string() + ":/data");
  const auto count = read_scalar_attr<std::int64_t>(data, "num_demos", H5T_NATIVE_INT64);
  std::vector<EpisodeSummary> out;
  for (int i = 0; i < static_cast<int>(count); ++i) {
    try {
      out.push_back(summarize(file, i));
    } catch (const Error& e) {
      EpisodeSummary broken;
      broken.index = i;
      const fs::path episode_file = dir / kEpisodeDirName / ("demo_" + std::to_string(i) + ".hdf5");
      broken.error = "episode " + std::to_string(i) + " ('" + episode_file.string() +
                     "') cannot be read: " + e.what();
      out.push_back(std::move(broken));
    }
  }
  return out;
}

}  // namespace vla::data
