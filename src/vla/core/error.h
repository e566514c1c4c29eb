// vla::Error — the one exception type for bad input, bad files and bad configs.
//
// Throw it where a caller (or a user) made a mistake they can fix; the message names the file,
// field or argument and says what was expected. Boundaries catch it: the CLI prints it and exits
// non-zero, the server answers 4xx, the runtime stops the robot safely.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace vla {

enum class ErrorCategory {
  kInvalidArgument,  // a value passed by the caller is out of range or malformed
  kBadFile,          // a file exists but its contents are not what its format requires
  kBadConfig,        // a config key is unknown, missing or of the wrong type
  kIo,               // the operating system refused: missing file, permission, disk full
  kUnsupported,      // valid input this build cannot handle (dtype, feature)
  kInternal,         // a broken invariant inside libvla; a bug to report
};

// A short lower-case name for messages and logs ("bad file", "bad config", ...).
std::string_view to_string(ErrorCategory category);

class Error : public std::runtime_error {
 public:
  Error(ErrorCategory category, const std::string& message);

  ErrorCategory category() const noexcept { return category_; }

 private:
  ErrorCategory category_;
};

// Shorthands so call sites read as the rule they enforce.
[[noreturn]] void throw_invalid_argument(const std::string& message);
[[noreturn]] void throw_bad_file(const std::string& message);
[[noreturn]] void throw_bad_config(const std::string& message);
[[noreturn]] void throw_io(const std::string& message);

}  // namespace vla
