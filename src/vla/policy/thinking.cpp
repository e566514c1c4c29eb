#include "vla/policy/thinking.h"

#include "vla/core/error.h"

namespace vla::policy {

void ThinkingOptions::validate() const {
  if (every < 1) {
    throw_invalid_argument("thinking: every must be >= 1 act() call, got " + std::to_string(every));
  }
  if (latent_every < 1) {
    throw_invalid_argument("thinking: latent_every must be >= 1 act() call, got " +
                           std::to_string(latent_every));
  }
  if (max_tokens < 1 || max_tokens > 256) {
    throw_invalid_argument("thinking: max_tokens must be in [1, 256], got " +
                           std::to_string(max_tokens));
  }
}

std::string with_thought(const std::string& instruction, const std::string& response) {
  if (response.empty()) return instruction;
  return instruction + " " + response;
}

}  // namespace vla::policy
