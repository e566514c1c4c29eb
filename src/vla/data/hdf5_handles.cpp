#include "vla/data/hdf5_handles.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "vla/core/os_error.h"
#include "vla/data/episode_summary.h"

namespace vla::data {

// HDF5's error-printing switch is per thread in a thread-safe build, so switching it off once
// would leave every other thread (a server's workers) printing HDF5 stack dumps; every open
// turns it off on its own thread instead (a cheap call).
void quiet_hdf5_errors_on_this_thread() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

namespace hdf5 {
namespace fs = std::filesystem;

void check(herr_t status, const std::string& what) {
  if (status < 0) throw_io("HDF5: " + what + " failed");
}

hid_t open_for_reading(const fs::path& path) {
  quiet_hdf5_errors_on_this_thread();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw_io("cannot read '" + path.string() + "': " + os_reason(errno));
  ::close(fd);
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) {
    throw_bad_file("'" + path.string() +
                   "' is not a readable HDF5 file (truncated or damaged): move it out of the "
                   "way to record that episode again");
  }
  return id;
}

std::string read_string_attr(hid_t object, const char* name) {
  H5 attr(H5Aopen(object, name, H5P_DEFAULT), H5Aclose, std::string("attribute ") + name);
  H5 type(H5Aget_type(attr), H5Tclose, "attr type");
  if (H5Tis_variable_str(type) > 0) {
    char* value = nullptr;
    H5 mem(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5Tget_cset(type));
    check(H5Aread(attr, mem, &value), "read attr");
    std::string out = value ? value : "";
    H5free_memory(value);
    return out;
  }
  const std::size_t size = H5Tget_size(type);
  std::string out(size, '\0');
  check(H5Aread(attr, type, out.data()), std::string("read attr ") + name);
  out.resize(std::strlen(out.c_str()));
  return out;
}

std::vector<hsize_t> dataset_dims(hid_t set) {
  H5 space(H5Dget_space(set), H5Sclose, "dataspace");
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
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

}  // namespace hdf5
}  // namespace vla::data
