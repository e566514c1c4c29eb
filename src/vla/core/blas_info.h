// Which BLAS the process actually loaded. Debian selects libblas.so.3 through alternatives, so
// the library torch links may be OpenBLAS or the slow reference BLAS; only the loaded symbols
// tell. `vla info` reports it and warns on the reference implementation (~5x slower training).
#pragma once

#include <string>

namespace vla {

struct BlasInfo {
  std::string name;    // "OpenBLAS", "reference BLAS", "none loaded", ...
  std::string detail;  // OpenBLAS config string, or the library path
  int threads = 0;     // BLAS thread count where the library reports one, else 0
  bool is_reference = false;
};

BlasInfo detect_blas();

}  // namespace vla
