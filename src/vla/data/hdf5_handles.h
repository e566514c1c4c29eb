// Internal to vla_data (HDF5 is a private dependency): the HDF5 id handle and read helpers shared
// by the episode dataset reader/writer (episode_dataset.cpp) and the episode summaries
// (episode_summary.cpp), so both report a missing object, a bad file or a failed read alike.
#pragma once

#include <hdf5.h>

#include <filesystem>
#include <string>
#include <vector>

#include "vla/core/error.h"

namespace vla::data::hdf5 {

// RAII for HDF5 ids; the close function matches the id's kind. An id < 0 (HDF5's failure) throws
// naming `what`, so a missing group, dataset or attribute reads as a bad file.
class H5 {
 public:
  H5(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw_bad_file("HDF5: cannot open " + what);
  }
  ~H5() {
    if (id_ >= 0) close_(id_);
  }
  H5(const H5&) = delete;
  H5& operator=(const H5&) = delete;
  operator hid_t() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void check(herr_t status, const std::string& what);

// Opens an existing HDF5 file read-only, with HDF5's error printing off on this thread. The OS is
// asked first, so a file that cannot be opened says why (permission denied, ...) and one that
// opens but is no HDF5 file says it is damaged.
hid_t open_for_reading(const std::filesystem::path& path);

std::string read_string_attr(hid_t object, const char* name);

template <typename T>
T read_scalar_attr(hid_t object, const char* name, hid_t type) {
  H5 attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose, std::string("attribute ") + name);
  T value{};
  check(H5Aread(attr, type, &value), std::string("read attr ") + name);
  return value;
}

std::vector<hsize_t> dataset_dims(hid_t set);

// The names of the links in `group`, in name order (none when HDF5 cannot list them).
std::vector<std::string> link_names(hid_t group);

}  // namespace vla::data::hdf5
