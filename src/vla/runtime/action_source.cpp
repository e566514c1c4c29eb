#include "vla/runtime/action_source.h"

#include "vla/core/error.h"
#include "vla/text/utf8.h"

namespace vla::runtime {

void validate_instruction(std::string_view instruction) {
  if (instruction.empty()) throw_invalid_argument("instruction must not be empty");
  if (instruction.size() > kMaxInstructionBytes) {
    throw_invalid_argument("instruction is " + std::to_string(instruction.size()) +
                           " bytes; at most " + std::to_string(kMaxInstructionBytes) +
                           " are allowed");
  }
  if (instruction.find('\0') != std::string_view::npos) {
    throw_invalid_argument("instruction must not contain NUL bytes");
  }
  if (!text::is_valid_utf8(instruction)) throw_invalid_argument("instruction is not valid UTF-8");
}

}  // namespace vla::runtime
