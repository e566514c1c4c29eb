#include "vla/data/episode_summary.h"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "vla/core/error.h"
#include "vla/core/os_error.h"
#include "vla/data/episode_dataset.h"

namespace vla::data {
namespace fs = std::filesystem;
namespace {

// RAII for HDF5 ids. episode_dataset.cpp keeps its own copy in an anonymous namespace; this one
// throws the same way so both readers report a missing object alike.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw_bad_file("HDF5: cannot open " + what);
  }
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

std::string string_attr(hid_t object, const char* name) {
  Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose, std::string("attribute ") + name);
  Handle type(H5Aget_type(attr), H5Tclose, "attribute type");
  if (H5Tis_variable_str(type) > 0) {
    char* value = nullptr;
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5Tget_cset(type));
    if (H5Aread(attr, mem, &value) < 0) throw_bad_file(std::string("cannot read ") + name);
    std::string out = value ? value : "";
    H5free_memory(value);
    return out;
  }
  std::string out(H5Tget_size(type), '\0');
  if (H5Aread(attr, type, out.data()) < 0) throw_bad_file(std::string("cannot read ") + name);
  out.resize(std::strlen(out.c_str()));
  return out;
}

template <typename T>
T scalar_attr(hid_t object, const char* name, hid_t type) {
  Handle attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose, std::string("attribute ") + name);
  T value{};
  if (H5Aread(attr, type, &value) < 0) throw_bad_file(std::string("cannot read ") + name);
  return value;
}

std::vector<hsize_t> dims_of(hid_t group, const char* name) {
  Handle set(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose, name);
  Handle space(H5Dget_space(set), H5Sclose, "dataspace");
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

bool has_link(hid_t group, const char* name) {
  return H5Lexists(group, name, H5P_DEFAULT) > 0;
}

std::vector<std::string> link_names(hid_t group) {
  std::vector<std::string> names;
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) return names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len =
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    std::string name(static_cast<std::size_t>(std::max<ssize_t>(len, 0)), '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1,
                       H5P_DEFAULT);
    names.push_back(name);
  }
  return names;
}

EpisodeSummary summarize(hid_t file, int index) {
  EpisodeSummary s;
  s.index = index;
  const std::string where = "/data/demo_" + std::to_string(index);
  Handle demo(H5Gopen2(file, where.c_str(), H5P_DEFAULT), H5Gclose, where);
  s.instruction = string_attr(demo, "instruction");
  s.target = string_attr(demo, "target");
  s.action_interface = string_attr(demo, "action_interface");
  s.seed = scalar_attr<std::uint64_t>(demo, "seed", H5T_NATIVE_UINT64);
  s.success = scalar_attr<std::uint8_t>(demo, "success", H5T_NATIVE_UINT8) != 0;
  s.has_annotations = H5Aexists(demo, "annotations") > 0;
  s.has_metadata = H5Aexists(demo, "metadata") > 0;
  const auto actions = dims_of(demo, "actions");
  if (actions.empty()) throw_bad_file(where + "/actions has no rows");
  s.length = actions[0];
  if (has_link(demo, "audio")) {
    const auto audio = dims_of(demo, "audio");
    s.audio_samples = audio.empty() ? 0 : audio[0];
  }
  Handle obs(H5Gopen2(demo, "obs", H5P_DEFAULT), H5Gclose, where + "/obs");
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

void quiet_hdf5_errors_on_this_thread() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

std::vector<EpisodeSummary> read_episode_summaries(const fs::path& dir) {
  quiet_hdf5_errors_on_this_thread();
  const fs::path index_path = dir / kEpisodeIndexName;
  const int fd = ::open(index_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw_io("cannot read '" + index_path.string() + "': " + os_reason(errno));
  ::close(fd);
  const hid_t id = H5Fopen(index_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw_bad_file("'" + index_path.string() + "' is not a readable HDF5 file");
  Handle file(id, H5Fclose, index_path.string());
  Handle data(H5Gopen2(file, "/data", H5P_DEFAULT), H5Gclose, index_path.string() + ":/data");
  const auto count = scalar_attr<std::int64_t>(data, "num_demos", H5T_NATIVE_INT64);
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
