#include "vla/core/blas_info.h"

#include <dlfcn.h>
#include <link.h>

#include <string_view>

namespace vla {
namespace {

// Finds the first loaded shared object whose file name contains `needle`.
std::string loaded_library_path(std::string_view needle) {
  struct Search {
    std::string_view needle;
    std::string found;
  } search{needle, {}};
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        auto* s = static_cast<Search*>(data);
        const std::string_view name = info->dlpi_name ? info->dlpi_name : "";
        if (name.find(s->needle) != std::string_view::npos) {
          s->found = std::string(name);
          return 1;
        }
        return 0;
      },
      &search);
  return search.found;
}

}  // namespace

BlasInfo detect_blas() {
  BlasInfo info;
  using ConfigFn = char* (*)();
  using ThreadsFn = int (*)();
  if (auto config = reinterpret_cast<ConfigFn>(dlsym(RTLD_DEFAULT, "openblas_get_config"))) {
    info.name = "OpenBLAS";
    info.detail = config();
    if (auto threads =
            reinterpret_cast<ThreadsFn>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"))) {
      info.threads = threads();
    }
    return info;
  }
  if (dlsym(RTLD_DEFAULT, "bli_info_get_version_str")) {
    info.name = "BLIS";
    return info;
  }
  if (dlsym(RTLD_DEFAULT, "mkl_get_max_threads")) {
    info.name = "Intel MKL";
    return info;
  }
  const std::string path = loaded_library_path("libblas");
  if (!path.empty()) {
    info.name = "reference BLAS";
    info.detail = path;
    info.is_reference = true;
    return info;
  }
  info.name = "none loaded";
  return info;
}

}  // namespace vla
