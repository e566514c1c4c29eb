#include "vla/policy/heads/command_grammar.h"

#include "vla/core/error.h"

namespace vla::policy {

CommandGrammar::CommandGrammar() {
  const int s0 = add_state();
  const int branch = literal(s0, "{\"action\": \"");
  // move
  const int d = literal(branch, "move\", \"params\": {\"distance\": ");
  int done = add_state();
  accept_[static_cast<std::size_t>(done)] = true;
  join(number(d), "}}", &done);
  // rotate
  const int a = literal(branch, "rotate\", \"params\": {\"angle\": ");
  int flag = -1;
  join(number(a), ", \"is_clockwise\": ", &flag);
  const int t = literal(flag, "true");
  const int f = literal(flag, "false");
  join({t, f}, "}}", &done);
}

int CommandGrammar::add_state() {
  std::array<std::int16_t, 128> row;
  row.fill(kReject);
  next_.push_back(row);
  accept_.push_back(false);
  return static_cast<int>(next_.size()) - 1;
}

void CommandGrammar::edge(int from, char c, int to) {
  auto& slot = next_[static_cast<std::size_t>(from)][static_cast<unsigned char>(c)];
  if (slot != kReject && slot != to)
    throw Error(ErrorCategory::kInternal, "command grammar is not deterministic");
  slot = static_cast<std::int16_t>(to);
}

int CommandGrammar::literal(int from, std::string_view s) {
  int cur = from;
  for (char c : s) {
    // Reuse an existing edge so shared prefixes ("move" / "rotate" share none, but literals
    // joined from several ends do) stay deterministic.
    int existing = next_[static_cast<std::size_t>(cur)][static_cast<unsigned char>(c)];
    if (existing != kReject) {
      cur = existing;
      continue;
    }
    const int n = add_state();
    edge(cur, c, n);
    cur = n;
  }
  return cur;
}

void CommandGrammar::join(const std::vector<int>& ends, std::string_view s, int* end) {
  // All ends share the first state after s[0]; the rest of s is one chain. When *end is given
  // (>= 0) the last character leads there instead of to a fresh state.
  const int first = (s.size() == 1 && *end >= 0) ? *end : add_state();
  for (int e : ends) edge(e, s[0], first);
  if (s.size() == 1) {
    *end = first;
    return;
  }
  int cur = first;
  for (std::size_t i = 1; i < s.size(); ++i) {
    const bool last = i + 1 == s.size();
    const int n = (last && *end >= 0) ? *end : add_state();
    edge(cur, s[i], n);
    cur = n;
  }
  *end = cur;
}

std::vector<int> CommandGrammar::number(int from) {
  const int zero = add_state(), i1 = add_state(), i2 = add_state(), i3 = add_state();
  const int dot = add_state(), f1 = add_state(), f2 = add_state();
  edge(from, '0', zero);
  for (char c = '1'; c <= '9'; ++c) edge(from, c, i1);
  for (char c = '0'; c <= '9'; ++c) {
    edge(i1, c, i2);
    edge(i2, c, i3);
    edge(dot, c, f1);
    edge(f1, c, f2);
  }
  for (int s : {zero, i1, i2, i3}) edge(s, '.', dot);
  return {zero, i1, i2, i3, f1, f2};
}

int CommandGrammar::step(int state, char c) const {
  const auto u = static_cast<unsigned char>(c);
  if (state < 0 || u >= 128) return kReject;
  return next_[static_cast<std::size_t>(state)][u];
}

int CommandGrammar::walk(int state, std::string_view text) const {
  for (char c : text) {
    state = step(state, c);
    if (state == kReject) return kReject;
  }
  return state;
}

bool CommandGrammar::accepts(std::string_view text) const {
  const int s = walk(start(), text);
  return s != kReject && accepting(s);
}

TokenMask::TokenMask(const CommandGrammar& grammar, const text::Tokenizer& tokenizer)
    : vocab_(tokenizer.vocab_size()) {
  const int states = grammar.num_states();
  table_.assign(static_cast<std::size_t>(states) * vocab_, CommandGrammar::kReject);
  std::vector<std::string> texts(vocab_);
  for (std::size_t id = 0; id < vocab_; ++id)
    texts[id] = tokenizer.token_text(static_cast<text::TokenId>(id));
  for (int s = 0; s < states; ++s) {
    bool any = false;
    for (std::size_t id = 0; id < vocab_; ++id) {
      if (texts[id].empty()) continue;
      const int n = grammar.walk(s, texts[id]);
      table_[static_cast<std::size_t>(s) * vocab_ + id] = static_cast<std::int16_t>(n);
      any = any || n != CommandGrammar::kReject;
    }
    if (!any && !grammar.accepting(s)) {
      throw_bad_config(
          "the tokenizer cannot spell the JSON command grammar (no token continues "
          "state " +
          std::to_string(s) + "); it needs single-character tokens for ASCII");
    }
  }
}

}  // namespace vla::policy
