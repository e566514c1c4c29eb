// CommandGrammar: a character-level DFA over the JSON command texts (vla/core/json_command.h):
//   {"action": "move", "params": {"distance": N}}
//   {"action": "rotate", "params": {"angle": N, "is_clockwise": B}}
// N: 0 | [1-9][0-9]{0,2}, optionally '.' and 1–2 digits (so 0 … 999.99; no sign, exponent or
// leading zeros); B: true | false. Spacing is fixed. The language is finite, so constrained
// decoding always ends, and every accepted string parses with parse_json_command().
//
// TokenMask lifts the DFA to a tokenizer's vocabulary: for every DFA state and every token id,
// the state reached after spelling the token's text (or −1 when the text leaves the grammar).
// It is computed once per tokenizer (states × vocabulary), so each decoding step is a lookup.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vla/text/tokenizer.h"

namespace vla::policy {

class CommandGrammar {
 public:
  CommandGrammar();
  static constexpr int kReject = -1;
  int start() const { return 0; }
  int step(int state, char c) const;  // next state or kReject
  int walk(int state, std::string_view text) const;
  bool accepting(int state) const { return accept_[static_cast<std::size_t>(state)]; }
  bool accepts(std::string_view text) const;
  int num_states() const { return static_cast<int>(next_.size()); }

 private:
  int add_state();
  void edge(int from, char c, int to);
  int literal(int from, std::string_view s);  // chain of states; returns the end
  std::vector<int> number(int from);          // returns the states where a number may end
  void join(const std::vector<int>& ends, std::string_view s, int* end);  // ends --s--> end

  std::vector<std::array<std::int16_t, 128>> next_;
  std::vector<bool> accept_;
};

class TokenMask {
 public:
  // Throws kBadConfig if some non-final state has no token that continues it (the vocabulary
  // cannot spell the grammar).
  TokenMask(const CommandGrammar& grammar, const text::Tokenizer& tokenizer);
  int next(int state, text::TokenId token) const {
    return table_[static_cast<std::size_t>(state) * vocab_ + static_cast<std::size_t>(token)];
  }
  std::size_t vocab_size() const { return vocab_; }
  const std::vector<std::int16_t>& table() const { return table_; }  // [states × vocab]

 private:
  std::size_t vocab_;
  std::vector<std::int16_t> table_;
};

}  // namespace vla::policy
