#include "vla/core/error.h"

namespace vla {

std::string_view to_string(ErrorCategory category) {
  switch (category) {
    case ErrorCategory::kInvalidArgument:
      return "invalid argument";
    case ErrorCategory::kBadFile:
      return "bad file";
    case ErrorCategory::kBadConfig:
      return "bad config";
    case ErrorCategory::kIo:
      return "i/o error";
    case ErrorCategory::kUnsupported:
      return "unsupported";
    case ErrorCategory::kInternal:
      return "internal error";
  }
  return "error";
}

Error::Error(ErrorCategory category, const std::string& message)
    : std::runtime_error(message), category_(category) {}

void throw_invalid_argument(const std::string& message) {
  throw Error(ErrorCategory::kInvalidArgument, message);
}
void throw_bad_file(const std::string& message) {
  throw Error(ErrorCategory::kBadFile, message);
}
void throw_bad_config(const std::string& message) {
  throw Error(ErrorCategory::kBadConfig, message);
}
void throw_io(const std::string& message) {
  throw Error(ErrorCategory::kIo, message);
}

}  // namespace vla
