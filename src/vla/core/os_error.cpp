#include "vla/core/os_error.h"

#include <cctype>
#include <cstring>

namespace vla {

std::string os_reason(int error) {
  std::string text = std::strerror(error);
  if (!text.empty()) text[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(text[0])));
  return text;
}

}  // namespace vla
