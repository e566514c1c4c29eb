// Think-before-act (InstructVLA, seed 002): the policy first answers its instruction in words
// (with the data kind `annotations` it learns "Rewritten: <the command restated>" for an explicit
// command and "Task: <the explicit command>" for a situated request), then reads that response
// with the instruction when it encodes the prefix its action expert reads. The response is the
// model's reasoning: Policy::act returns it (PolicyOutput::thought) so a runtime can show it.
//
// Reasoning is the slow part (a greedy decode of up to max_tokens tokens), so it runs at a lower
// rate than the actions: once every `every` act() calls, the response cached in between
// (language-response caching; dual-frequency inference).
#pragma once

#include <cstdint>
#include <string>

namespace vla::policy {

struct ThinkingOptions {
  bool enabled = false;
  std::int64_t every = 1;        // reason at act() calls 0, every, 2·every, …
  std::int64_t max_tokens = 24;  // of the response
  // Latent-action caching, with or without thinking: the prefix the action head reads (the
  // latent actions, or the whole prefix without latent queries) is encoded at every
  // latent_every-th act() call and reused in between, so only the action expert runs at the
  // other calls. Within the window the actions do not see new images or states (open loop, new
  // noise). 1 = encode at every call.
  std::int64_t latent_every = 1;
  void validate() const;  // throws vla::Error (invalid argument) naming the field
};

// The instruction an action is conditioned on after thinking: "<instruction> <response>". The
// data kind `thought` (train/example_source.h) trains on the same form.
std::string with_thought(const std::string& instruction, const std::string& response);

}  // namespace vla::policy
