#include "vla/data/episode_dataset.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/os_error.h"
#include "vla/data/episode_summary.h"
#include "vla/data/hdf5_handles.h"

namespace vla::data {
namespace fs = std::filesystem;
namespace {

using hdf5::check;
using hdf5::dataset_dims;
using hdf5::H5;
using hdf5::link_names;
using hdf5::open_for_reading;
using hdf5::read_scalar_attr;
using hdf5::read_string_attr;

// An HDF5 file built in memory (core driver, no backing store). Its bytes reach the disk only
// through write_file_atomic (temp + fsync + rename, every step checked), so a full disk fails
// that one write and nothing torn is ever renamed into place. HDF5 writing the file itself
// defers most writes to H5Fclose, whose failure a destructor cannot report.
class MemoryFile {
 public:
  explicit MemoryFile(fs::path target) : target_(std::move(target)) {
    quiet_hdf5_errors_on_this_thread();
    H5 access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access list");
    check(H5Pset_fapl_core(access, 1 << 20, /*backing_store=*/0), "H5Pset_fapl_core");
    // The name only identifies the file inside HDF5; nothing is created under it.
    id_ = H5Fcreate((target_.string() + ".in-memory").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access);
    if (id_ < 0) throw_io("HDF5: cannot create " + target_.string() + " in memory");
  }
  ~MemoryFile() {
    if (id_ >= 0) H5Fclose(id_);
  }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  operator hid_t() const { return id_; }

  // Writes the finished file to its target atomically; every object in it must be closed.
  void save() {
    const std::string what = target_.string();
    check(H5Fflush(id_, H5F_SCOPE_LOCAL), "flush of " + what);
    const ssize_t size = H5Fget_file_image(id_, nullptr, 0);
    if (size <= 0) throw_io("HDF5: cannot get the image of " + what);
    std::string image(static_cast<std::size_t>(size), '\0');
    if (H5Fget_file_image(id_, image.data(), image.size()) != size) {
      throw_io("HDF5: cannot copy the image of " + what);
    }
    check(H5Fclose(std::exchange(id_, -1)), "close of " + what);
    write_file_atomic(target_, image);
  }

 private:
  fs::path target_;
  hid_t id_ = -1;
};

// Temporaries are writes a crash interrupted: never complete, safe to delete. write_file_atomic
// names them ".<name>.tmp<random>"; older versions wrote "<name>.tmp".
void remove_temporaries(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const bool atomic_temp =
        name.size() > 1 && name[0] == '.' && name.find(".tmp") != std::string::npos;
    if (!atomic_temp && entry.path().extension() != ".tmp") continue;
    std::error_code ec;
    fs::remove(entry.path(), ec);
    if (ec) {
      throw_io("cannot remove the leftover temporary '" + entry.path().string() +
               "': " + os_reason(ec.value()));
    }
  }
}

std::string demo_name(int i) {
  return "demo_" + std::to_string(i);
}
fs::path episode_path(const fs::path& dir, int i) {
  return dir / kEpisodeDirName / (demo_name(i) + ".hdf5");
}

void write_string_attr(hid_t object, const char* name, const std::string& value) {
  H5 type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  check(H5Tset_size(type, std::max<std::size_t>(1, value.size())), "H5Tset_size");
  check(H5Tset_cset(type, H5T_CSET_UTF8), "H5Tset_cset");
  H5 space(H5Screate(H5S_SCALAR), H5Sclose, "scalar space");
  H5 attr(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, name);
  check(H5Awrite(attr, type, value.empty() ? "" : value.data()), std::string("write attr ") + name);
}

template <typename T>
void write_scalar_attr(hid_t object, const char* name, hid_t type, T value) {
  H5 space(H5Screate(H5S_SCALAR), H5Sclose, "scalar space");
  H5 attr(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, name);
  check(H5Awrite(attr, type, &value), std::string("write attr ") + name);
}

// A dataset of `dims`, chunked per time step and gzip-compressed (images compress well).
void write_dataset(hid_t group, const char* name, hid_t type, const std::vector<hsize_t>& dims,
                   const void* data) {
  H5 space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, name);
  H5 props(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "dcpl");
  if (!dims.empty() && dims[0] > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;
    check(H5Pset_chunk(props, static_cast<int>(chunk.size()), chunk.data()), "H5Pset_chunk");
    check(H5Pset_deflate(props, 4), "H5Pset_deflate");
  }
  H5 set(H5Dcreate2(group, name, type, space, H5P_DEFAULT, props, H5P_DEFAULT), H5Dclose, name);
  if (data != nullptr) check(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
}

std::vector<std::vector<double>> read_matrix(hid_t group, const char* name) {
  H5 set(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose, name);
  const auto dims = dataset_dims(set);
  if (dims.size() != 2) throw_bad_file(std::string("HDF5 dataset ") + name + " must be 2-D");
  std::vector<double> flat(dims[0] * dims[1]);
  if (!flat.empty())
    check(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, flat.data()), name);
  std::vector<std::vector<double>> rows(dims[0]);
  for (hsize_t i = 0; i < dims[0]; ++i) {
    rows[i].assign(flat.begin() + i * dims[1], flat.begin() + (i + 1) * dims[1]);
  }
  return rows;
}

}  // namespace

void Episode::validate() const {
  const std::size_t t = actions.size();
  auto bad = [](const std::string& m) { throw_invalid_argument("episode: " + m); };
  if (states.size() != t || rewards.size() != t || dones.size() != t) {
    bad("states, actions, rewards and dones must all have one entry per step");
  }
  if (!front.empty() && front.size() != t) bad("front must be empty or have one image per step");
  if (!depth_mm.empty() && depth_mm.size() != t) bad("depth_mm must be empty or one per step");
  if (!action_texts.empty() && action_texts.size() != t)
    bad("action_texts must be empty or one per step");
  if (!timestamps.empty() && timestamps.size() != t)
    bad("timestamps must be empty or one per step");
  for (std::size_t i = 1; i < t; ++i) {
    if (states[i].size() != states[0].size() || actions[i].size() != actions[0].size()) {
      bad("state/action width changes at step " + std::to_string(i));
    }
  }
  for (const Image& im : front) {
    if (im.width != front[0].width || im.height != front[0].height || im.channels != 3) {
      bad("front images must all be RGB of one size");
    }
  }
  if (!depth_mm.empty() && front.empty()) bad("depth needs the front images (for its size)");
  for (const auto& [name, images] : cameras) {
    if (name.empty() || name == "state" || (name == "front" && !front.empty())) {
      bad("camera name '" + name + "' clashes with another obs dataset");
    }
    if (images.size() != t) bad("camera " + name + " must have one image per step");
    for (const Image& im : images) {
      if (im.width != images[0].width || im.height != images[0].height || im.channels != 3) {
        bad("camera " + name + " images must all be RGB of one size");
      }
    }
  }
  for (const auto& [name, rows] : extra_actions) {
    if (name.rfind("actions_", 0) != 0 || name == "actions_text") {
      bad("extra action '" + name + "' must be named actions_<space>");
    }
    if (rows.size() != t) bad(name + " must have one entry per step");
    for (const auto& r : rows) {
      if (r.size() != rows[0].size()) bad(name + " width changes");
    }
  }
  if (!audio.empty() && audio_sample_rate_hz <= 0) bad("audio_sample_rate_hz must be > 0");
  for (const auto& d : depth_mm) {
    if (d.size() != static_cast<std::size_t>(front[0].width) * front[0].height) {
      bad("depth_mm entries must be width*height of the front images");
    }
  }
}

EpisodeWriter::EpisodeWriter(fs::path dir, nlohmann::json env_args)
    : dir_(std::move(dir)), env_args_(std::move(env_args)) {
  std::error_code ec;
  fs::create_directories(dir_ / kEpisodeDirName, ec);
  if (ec) {
    throw_io("cannot create '" + (dir_ / kEpisodeDirName).string() + "': " + os_reason(ec.value()));
  }
  remove_temporaries(dir_ / kEpisodeDirName);
  remove_temporaries(dir_);
  // Completed episodes are contiguous from 0: each is renamed into place only when whole, and
  // the next one starts only after that.
  while (fs::exists(episode_path(dir_, count_))) {
    const fs::path path = episode_path(dir_, count_);
    H5 file(open_for_reading(path), H5Fclose, path.string());
    H5 group(H5Gopen2(file, ("/data/" + demo_name(count_)).c_str(), H5P_DEFAULT), H5Gclose,
             path.string() + ":/data/" + demo_name(count_));
    total_samples_ += read_scalar_attr<std::uint64_t>(group, "num_samples", H5T_NATIVE_UINT64);
    ++count_;
  }
  write_index();
}

void EpisodeWriter::append(const Episode& e) {
  e.validate();
  const int index = count_;
  MemoryFile file(episode_path(dir_, index));
  {
    H5 data(H5Gcreate2(file, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "/data");
    H5 demo(H5Gcreate2(data, demo_name(index).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            H5Gclose, demo_name(index));
    H5 obs(H5Gcreate2(demo, "obs", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "obs");
    const hsize_t t = e.num_samples();
    if (!e.front.empty()) {
      const hsize_t h = e.front[0].height, w = e.front[0].width;
      std::vector<std::uint8_t> flat;
      flat.reserve(t * h * w * 3);
      for (const Image& im : e.front) flat.insert(flat.end(), im.pixels.begin(), im.pixels.end());
      write_dataset(obs, "front", H5T_NATIVE_UINT8, {t, h, w, 3}, flat.data());
      if (!e.depth_mm.empty()) {
        std::vector<std::uint16_t> depth;
        depth.reserve(t * h * w);
        for (const auto& d : e.depth_mm) depth.insert(depth.end(), d.begin(), d.end());
        write_dataset(obs, "front_depth", H5T_NATIVE_UINT16, {t, h, w}, depth.data());
      }
    }
    auto flatten = [](const std::vector<std::vector<double>>& rows) {
      std::vector<double> flat;
      for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
      return flat;
    };
    const hsize_t ds = t ? e.states[0].size() : 0, da = t ? e.actions[0].size() : 0;
    write_dataset(obs, "state", H5T_NATIVE_DOUBLE, {t, ds}, flatten(e.states).data());
    write_dataset(demo, "actions", H5T_NATIVE_DOUBLE, {t, da}, flatten(e.actions).data());
    write_dataset(demo, "rewards", H5T_NATIVE_DOUBLE, {t}, e.rewards.data());
    write_dataset(demo, "dones", H5T_NATIVE_UINT8, {t}, e.dones.data());
    if (!e.action_texts.empty()) {
      H5 type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
      H5Tset_size(type, H5T_VARIABLE);
      H5Tset_cset(type, H5T_CSET_UTF8);
      std::vector<const char*> texts;
      for (const auto& s : e.action_texts) texts.push_back(s.c_str());
      write_dataset(demo, "actions_text", type, {t}, texts.data());
    }
    if (!e.timestamps.empty()) {
      write_dataset(demo, "timestamps", H5T_NATIVE_DOUBLE, {t}, e.timestamps.data());
    }
    for (const auto& [name, images] : e.cameras) {
      const hsize_t h = images[0].height, w = images[0].width;
      std::vector<std::uint8_t> flat;
      flat.reserve(t * h * w * 3);
      for (const Image& im : images) flat.insert(flat.end(), im.pixels.begin(), im.pixels.end());
      write_dataset(obs, name.c_str(), H5T_NATIVE_UINT8, {t, h, w, 3}, flat.data());
    }
    for (const auto& [name, rows] : e.extra_actions) {
      const hsize_t d = t ? rows[0].size() : 0;
      write_dataset(demo, name.c_str(), H5T_NATIVE_DOUBLE, {t, d}, flatten(rows).data());
    }
    if (!e.audio.empty()) {
      // One chunk per second of sound (per-step chunks would be tiny).
      const hsize_t n = e.audio.size();
      H5 space(H5Screate_simple(1, &n, nullptr), H5Sclose, "audio");
      H5 props(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "dcpl");
      const hsize_t chunk = std::min<hsize_t>(n, static_cast<hsize_t>(e.audio_sample_rate_hz));
      check(H5Pset_chunk(props, 1, &chunk), "H5Pset_chunk");
      check(H5Pset_deflate(props, 4), "H5Pset_deflate");
      H5 set(H5Dcreate2(demo, "audio", H5T_NATIVE_FLOAT, space, H5P_DEFAULT, props, H5P_DEFAULT),
             H5Dclose, "audio");
      check(H5Dwrite(set, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, e.audio.data()),
            "audio");
      write_scalar_attr<std::int64_t>(set, "sample_rate_hz", H5T_NATIVE_INT64,
                                      e.audio_sample_rate_hz);
    }
    if (!e.annotations.empty()) write_string_attr(demo, "annotations", e.annotations);
    if (!e.metadata.empty()) write_string_attr(demo, "metadata", e.metadata);
    write_string_attr(demo, "instruction", e.instruction);
    write_string_attr(demo, "target", e.target);
    write_string_attr(demo, "action_interface", e.action_interface);
    write_scalar_attr<std::uint64_t>(demo, "seed", H5T_NATIVE_UINT64, e.seed);
    write_scalar_attr<std::uint8_t>(demo, "success", H5T_NATIVE_UINT8, e.success ? 1 : 0);
    write_scalar_attr<std::uint64_t>(demo, "num_samples", H5T_NATIVE_UINT64, t);
  }
  file.save();  // throws when the disk is full: count_ and the index stay as they were
  ++count_;
  total_samples_ += e.num_samples();
  write_index();
}

void EpisodeWriter::write_index() const {
  MemoryFile file(dir_ / kEpisodeIndexName);
  {
    H5 data(H5Gcreate2(file, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "/data");
    write_scalar_attr<std::uint64_t>(data, "total", H5T_NATIVE_UINT64, total_samples_);
    write_scalar_attr<std::int64_t>(data, "num_demos", H5T_NATIVE_INT64, count_);
    write_string_attr(data, "env_args", env_args_.dump());
    write_string_attr(data, "format", "libvla-episodes-1");
    for (int i = 0; i < count_; ++i) {
      // Relative target: HDF5 resolves it against the index file's own directory.
      const std::string target = std::string(kEpisodeDirName) + "/" + demo_name(i) + ".hdf5";
      check(H5Lcreate_external(target.c_str(), ("/data/" + demo_name(i)).c_str(), data,
                               demo_name(i).c_str(), H5P_DEFAULT, H5P_DEFAULT),
            "external link " + demo_name(i));
    }
  }
  file.save();
}

EpisodeReader::EpisodeReader(const fs::path& path)
    : index_path_(fs::is_directory(path) ? path / kEpisodeIndexName : path) {
  if (!fs::exists(index_path_)) throw_io("no episode index at " + index_path_.string());
  H5 file(open_for_reading(index_path_), H5Fclose, index_path_.string());
  H5 data(H5Gopen2(file, "/data", H5P_DEFAULT), H5Gclose, index_path_.string() + ":/data");
  count_ = static_cast<int>(read_scalar_attr<std::int64_t>(data, "num_demos", H5T_NATIVE_INT64));
  env_args_ = nlohmann::json::parse(read_string_attr(data, "env_args"), nullptr, false);
}

Episode EpisodeReader::read(int index) const {
  if (index < 0 || index >= count_) {
    throw_invalid_argument("episode " + std::to_string(index) + " out of range [0, " +
                           std::to_string(count_) + ") in " + index_path_.string());
  }
  H5 file(open_for_reading(index_path_), H5Fclose, index_path_.string());
  const std::string where = "/data/" + demo_name(index);
  H5 demo(H5Gopen2(file, where.c_str(), H5P_DEFAULT), H5Gclose, index_path_.string() + ":" + where);
  Episode e;
  e.instruction = read_string_attr(demo, "instruction");
  e.target = read_string_attr(demo, "target");
  e.action_interface = read_string_attr(demo, "action_interface");
  e.seed = read_scalar_attr<std::uint64_t>(demo, "seed", H5T_NATIVE_UINT64);
  e.success = read_scalar_attr<std::uint8_t>(demo, "success", H5T_NATIVE_UINT8) != 0;
  if (H5Aexists(demo, "metadata") > 0) e.metadata = read_string_attr(demo, "metadata");
  if (H5Aexists(demo, "annotations") > 0) e.annotations = read_string_attr(demo, "annotations");
  H5 obs(H5Gopen2(demo, "obs", H5P_DEFAULT), H5Gclose, where + "/obs");
  e.states = read_matrix(obs, "state");
  e.actions = read_matrix(demo, "actions");
  const std::size_t t = e.actions.size();
  e.rewards.resize(t);
  e.dones.resize(t);
  {
    H5 set(H5Dopen2(demo, "rewards", H5P_DEFAULT), H5Dclose, "rewards");
    if (t)
      check(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, e.rewards.data()),
            "rewards");
    H5 dones(H5Dopen2(demo, "dones", H5P_DEFAULT), H5Dclose, "dones");
    if (t)
      check(H5Dread(dones, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, e.dones.data()),
            "dones");
  }
  if (H5Lexists(demo, "timestamps", H5P_DEFAULT) > 0) {
    H5 set(H5Dopen2(demo, "timestamps", H5P_DEFAULT), H5Dclose, "timestamps");
    if (dataset_dims(set) != std::vector<hsize_t>{t})
      throw_bad_file(where + "/timestamps must be [T]");
    e.timestamps.resize(t);
    if (t)
      check(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, e.timestamps.data()),
            "timestamps");
  }
  if (H5Lexists(obs, "front", H5P_DEFAULT) > 0) {
    H5 set(H5Dopen2(obs, "front", H5P_DEFAULT), H5Dclose, "front");
    const auto dims = dataset_dims(set);
    if (dims.size() != 4 || dims[3] != 3 || dims[0] != t)
      throw_bad_file(where + "/obs/front must be [T, H, W, 3]");
    std::vector<std::uint8_t> flat(dims[0] * dims[1] * dims[2] * 3);
    if (!flat.empty())
      check(H5Dread(set, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, flat.data()), "front");
    const std::size_t frame = dims[1] * dims[2] * 3;
    for (hsize_t i = 0; i < dims[0]; ++i) {
      Image im(static_cast<int>(dims[2]), static_cast<int>(dims[1]), 3);
      std::copy(flat.begin() + i * frame, flat.begin() + (i + 1) * frame, im.pixels.begin());
      e.front.push_back(std::move(im));
    }
    if (H5Lexists(obs, "front_depth", H5P_DEFAULT) > 0) {
      H5 dset(H5Dopen2(obs, "front_depth", H5P_DEFAULT), H5Dclose, "front_depth");
      const std::size_t pixels = dims[1] * dims[2];
      std::vector<std::uint16_t> depth(t * pixels);
      if (!depth.empty())
        check(H5Dread(dset, H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, depth.data()),
              "depth");
      for (std::size_t i = 0; i < t; ++i) {
        e.depth_mm.emplace_back(depth.begin() + i * pixels, depth.begin() + (i + 1) * pixels);
      }
    }
  }
  // Extra cameras and action spaces: every other [T, H, W, 3] obs dataset, every actions_<x>.
  for (const std::string& name : link_names(obs)) {
    if (name == "front" || name == "front_depth" || name == "state") continue;
    H5 set(H5Dopen2(obs, name.c_str(), H5P_DEFAULT), H5Dclose, name);
    const auto dims = dataset_dims(set);
    if (dims.size() != 4 || dims[3] != 3 || dims[0] != t) continue;
    std::vector<std::uint8_t> flat(dims[0] * dims[1] * dims[2] * 3);
    if (!flat.empty())
      check(H5Dread(set, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, flat.data()), name);
    const std::size_t frame = dims[1] * dims[2] * 3;
    auto& images = e.cameras[name];
    for (hsize_t i = 0; i < dims[0]; ++i) {
      Image im(static_cast<int>(dims[2]), static_cast<int>(dims[1]), 3);
      std::copy(flat.begin() + i * frame, flat.begin() + (i + 1) * frame, im.pixels.begin());
      images.push_back(std::move(im));
    }
  }
  for (const std::string& name : link_names(demo)) {
    if (name.rfind("actions_", 0) != 0 || name == "actions_text") continue;
    e.extra_actions[name] = read_matrix(demo, name.c_str());
  }
  if (H5Lexists(demo, "audio", H5P_DEFAULT) > 0) {
    H5 set(H5Dopen2(demo, "audio", H5P_DEFAULT), H5Dclose, "audio");
    const auto dims = dataset_dims(set);
    if (dims.size() != 1) throw_bad_file(where + "/audio must be [N]");
    e.audio.resize(dims[0]);
    if (!e.audio.empty())
      check(H5Dread(set, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, e.audio.data()), "audio");
    e.audio_sample_rate_hz =
        static_cast<int>(read_scalar_attr<std::int64_t>(set, "sample_rate_hz", H5T_NATIVE_INT64));
  }
  if (H5Lexists(demo, "actions_text", H5P_DEFAULT) > 0) {
    H5 set(H5Dopen2(demo, "actions_text", H5P_DEFAULT), H5Dclose, "actions_text");
    H5 type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    std::vector<char*> texts(t, nullptr);
    if (t) check(H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, texts.data()), "actions_text");
    for (char* s : texts) {
      e.action_texts.emplace_back(s ? s : "");
      H5free_memory(s);
    }
  }
  return e;
}

AudioClip audio_window(const Episode& ep, std::size_t t, double window_s) {
  AudioClip clip;
  clip.sample_rate_hz = ep.audio_sample_rate_hz;
  if (ep.audio.empty()) return clip;
  if (t >= ep.timestamps.size()) {
    throw_invalid_argument(
        "audio_window: the episode has a sound track but no timestamp for step " +
        std::to_string(t));
  }
  const double rate = ep.audio_sample_rate_hz;
  const auto n = static_cast<std::int64_t>(std::lround(window_s * rate));
  const auto end = static_cast<std::int64_t>(std::llround(ep.timestamps[t] * rate));
  clip.samples.assign(static_cast<std::size_t>(n), 0.0f);
  const auto size = static_cast<std::int64_t>(ep.audio.size());
  for (std::int64_t k = std::max<std::int64_t>(0, end - n); k < std::min(end, size); ++k) {
    clip.samples[static_cast<std::size_t>(k - (end - n))] = ep.audio[static_cast<std::size_t>(k)];
  }
  return clip;
}

}  // namespace vla::data
