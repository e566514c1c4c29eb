// The text of an errno value as libvla's messages print it, after the path it concerns:
// "cannot write 'out/demo_0.hdf5': no space left on device".
#pragma once

#include <string>

namespace vla {

// strerror(error) with a lower-case first letter ("permission denied").
std::string os_reason(int error);

}  // namespace vla
