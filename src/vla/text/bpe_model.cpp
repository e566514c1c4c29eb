#include "vla/text/bpe_model.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <queue>

#include "vla/text/utf8.h"

namespace vla::text {
namespace {

using json_fields::Where;
using nlohmann::json;
namespace jf = json_fields;

// A symbol of the word being merged: a token id and its neighbours in a doubly linked list.
struct Symbol {
  TokenId id;
  int prev;
  int next;
  bool alive;
};

// A candidate merge of symbols[pos] with its right neighbour; the heap pops the lowest rank,
// then the leftmost position, which is the order the reference applies merges in.
struct Candidate {
  std::uint32_t rank;
  int pos;
  TokenId result;
  bool operator>(const Candidate& other) const {
    return rank != other.rank ? rank > other.rank : pos > other.pos;
  }
};

}  // namespace

std::unique_ptr<BpeModel> BpeModel::from_json(const json& model, const Where& where) {
  jf::require_object(model, where);
  if (const json* type = jf::optional(model, "type")) {
    const std::string name = jf::require_string(*type, where.field("type"));
    if (name != "BPE") {
      jf::fail(where.field("type"), "'" + name +
                                        "' is not supported (only BPE; SentencePiece "
                                        "models load through SentencePieceTokenizer)");
    }
  }
  std::unique_ptr<BpeModel> bpe(new BpeModel());

  const Where vocab_at = where.field("vocab");
  const json& vocab = jf::require_object(jf::require(model, "vocab", where), vocab_at);
  // Ids index a table, so a stray huge id in a malformed file must not size it.
  const long long id_limit = std::max<long long>(4 * static_cast<long long>(vocab.size()), 1 << 20);
  TokenId max_id = -1;
  // Field paths are only spelled out on failure: a vocabulary has ~10^5 entries.
  for (auto it = vocab.begin(); it != vocab.end(); ++it) {
    const json& id_json = it.value();
    if (!id_json.is_number_integer()) jf::fail(vocab_at.field(it.key()), "must be an integer");
    const long long id = id_json.get<long long>();
    if (id < 0 || id >= id_limit) {
      jf::fail(vocab_at.field(it.key()), "is " + std::to_string(id) + ", not a token id in [0, " +
                                             std::to_string(id_limit) + ")");
    }
    max_id = std::max(max_id, static_cast<TokenId>(id));
  }
  // Each token string is stored once, in id_to_token_; the look-up map holds views of it.
  bpe->id_to_token_.resize(static_cast<std::size_t>(max_id) + 1);
  bpe->id_present_.assign(bpe->id_to_token_.size(), false);
  bpe->vocab_.reserve(vocab.size());
  for (auto it = vocab.begin(); it != vocab.end(); ++it) {
    const auto id = static_cast<TokenId>(it.value().get<long long>());
    std::string_view stored;
    if (!bpe->id_present_[id]) {
      bpe->id_to_token_[id] = it.key();
      bpe->id_present_[id] = true;
      stored = bpe->id_to_token_[id];
    } else {
      stored = bpe->duplicate_spellings_.emplace_back(it.key());  // two spellings, one id
    }
    bpe->vocab_.emplace(stored, id);
  }

  bpe->continuing_subword_prefix_ = jf::string_or(model, "continuing_subword_prefix", "", where);
  bpe->end_of_word_suffix_ = jf::string_or(model, "end_of_word_suffix", "", where);
  bpe->fuse_unk_ = jf::bool_or(model, "fuse_unk", false, where);
  bpe->byte_fallback_ = jf::bool_or(model, "byte_fallback", false, where);
  bpe->ignore_merges_ = jf::bool_or(model, "ignore_merges", false, where);
  if (const json* unk = jf::optional(model, "unk_token")) {
    const std::string name = jf::require_string(*unk, where.field("unk_token"));
    const auto id = bpe->token_to_id(name);
    if (!id)
      jf::fail(where.field("unk_token"), "names '" + name + "', which is not in model.vocab");
    bpe->unk_id_ = *id;
  }
  bpe->byte_tokens_.fill(-1);
  if (bpe->byte_fallback_) {
    for (int b = 0; b < 256; ++b) {
      char name[8];
      std::snprintf(name, sizeof(name), "<0x%02X>", b);
      if (const auto id = bpe->token_to_id(name)) bpe->byte_tokens_[b] = *id;
    }
  }

  const Where merges_at = where.field("merges");
  const json& merges = jf::require_array(jf::require(model, "merges", where), merges_at);
  bpe->merges_.reserve(merges.size());
  const std::size_t prefix_len = bpe->continuing_subword_prefix_.size();
  std::string_view left, right;
  std::string merged;
  for (std::size_t i = 0; i < merges.size(); ++i) {
    const auto at = [&] { return merges_at.index(i); };
    const json& merge = merges[i];
    if (merge.is_string()) {
      // Older files spell a merge "left right"; tokens never contain a space in that format.
      const std::string_view text = merge.get_ref<const std::string&>();
      const std::size_t space = text.find(' ');
      if (space == std::string::npos || text.find(' ', space + 1) != std::string::npos) {
        jf::fail(at(), "must be two tokens separated by one space");
      }
      left = text.substr(0, space);
      right = text.substr(space + 1);
    } else if (merge.is_array() && merge.size() == 2 && merge[0].is_string() &&
               merge[1].is_string()) {
      left = merge[0].get_ref<const std::string&>();
      right = merge[1].get_ref<const std::string&>();
    } else {
      jf::fail(at(), "must be a string \"left right\" or a pair of strings [\"left\", \"right\"]");
    }
    const auto left_id = bpe->token_to_id(left);
    const auto right_id = bpe->token_to_id(right);
    if (!left_id || !right_id) {
      jf::fail(at(),
               "uses '" + std::string(left_id ? right : left) + "', which is not in model.vocab");
    }
    // The merged token drops the right part's continuing-subword prefix ("##").
    const bool prefixed =
        prefix_len > 0 && right.substr(0, prefix_len) == bpe->continuing_subword_prefix_;
    merged.assign(left);
    merged.append(prefixed ? right.substr(prefix_len) : right);
    const auto merged_id = bpe->token_to_id(merged);
    if (!merged_id) jf::fail(at(), "produces '" + merged + "', which is not in model.vocab");
    // Like the reference, a repeated pair keeps the later rank.
    bpe->merges_[pair_key(*left_id, *right_id)] = {static_cast<std::uint32_t>(i), *merged_id};
  }
  return bpe;
}

std::optional<TokenId> BpeModel::token_to_id(std::string_view token) const {
  const auto it = vocab_.find(token);
  if (it == vocab_.end()) return std::nullopt;
  return it->second;
}

const std::string* BpeModel::id_to_token(TokenId id) const {
  if (id < 0 || static_cast<std::size_t>(id) >= id_to_token_.size() || !id_present_[id])
    return nullptr;
  return &id_to_token_[id];
}

void BpeModel::encode_word(std::string_view word, std::vector<TokenId>& out) const {
  if (word.empty()) return;
  if (ignore_merges_) {
    if (const auto id = token_to_id(word)) {
      out.push_back(*id);
      return;
    }
  }
  const bool cacheable = word.size() <= kMaxCachedWordBytes;
  if (cacheable) {
    std::shared_lock lock(cache_mutex_);
    const auto it = cache_.find(word);
    if (it != cache_.end()) {
      out.insert(out.end(), it->second.begin(), it->second.end());
      return;
    }
  }
  const std::size_t first = out.size();
  merge_word(word, out);
  if (cacheable) {
    std::unique_lock lock(cache_mutex_);
    // A full cache stops growing rather than evicting: the common words came first.
    if (cache_.size() < kMaxCacheEntries) {
      cache_.emplace(std::string(word), std::vector<TokenId>(out.begin() + first, out.end()));
    }
  }
}

void BpeModel::merge_word(std::string_view word, std::vector<TokenId>& out) const {
  std::vector<Symbol> symbols;
  symbols.reserve(word.size());
  bool previous_unk = false;
  const auto push = [&](TokenId id) {
    const int index = static_cast<int>(symbols.size());
    symbols.push_back({id, index - 1, -1, true});
    if (index > 0) symbols[index - 1].next = index;
  };
  std::string piece;
  for (std::size_t pos = 0; pos < word.size();) {
    // A byte that is not well-formed UTF-8 (possible when the pipeline is not byte-level)
    // is a one-byte "character"; it can only be a byte-fallback token or unk.
    const std::size_t n = std::max<std::size_t>(utf8_char_length(word, pos), 1);
    const std::string_view ch = word.substr(pos, n);
    const bool is_first = pos == 0;
    pos += n;
    const bool is_last = pos >= word.size();
    piece.clear();
    if (!is_first) piece += continuing_subword_prefix_;
    piece += ch;
    if (is_last) piece += end_of_word_suffix_;
    if (const auto id = token_to_id(piece)) {
      push(*id);
      previous_unk = false;
      continue;
    }
    if (byte_fallback_) {
      bool all = true;
      for (char c : ch) all = all && byte_tokens_[static_cast<unsigned char>(c)] >= 0;
      if (all) {
        for (char c : ch) push(byte_tokens_[static_cast<unsigned char>(c)]);
        previous_unk = false;
        continue;
      }
    }
    if (unk_id_) {
      // Without an unk token the reference drops the character; with fuse_unk a run of unknown
      // characters becomes one unk.
      if (!(fuse_unk_ && previous_unk)) push(*unk_id_);
      previous_unk = true;
    }
  }

  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>> heap;
  const auto consider = [&](int pos) {
    const int next = symbols[pos].next;
    if (next < 0) return;
    const auto it = merges_.find(pair_key(symbols[pos].id, symbols[next].id));
    if (it != merges_.end()) heap.push({it->second.rank, pos, it->second.result});
  };
  for (int i = 0; i + 1 < static_cast<int>(symbols.size()); ++i) consider(i);

  while (!heap.empty()) {
    const Candidate top = heap.top();
    heap.pop();
    Symbol& left = symbols[top.pos];
    if (!left.alive || left.next < 0) continue;
    // Stale entries (a neighbour already merged away) no longer name the current pair.
    const auto it = merges_.find(pair_key(left.id, symbols[left.next].id));
    if (it == merges_.end() || it->second.result != top.result) continue;
    Symbol& right = symbols[left.next];
    left.id = top.result;
    right.alive = false;
    left.next = right.next;
    if (right.next >= 0) symbols[right.next].prev = top.pos;
    if (left.prev >= 0) consider(left.prev);
    consider(top.pos);
  }
  for (int i = symbols.empty() ? -1 : 0; i >= 0; i = symbols[i].next) out.push_back(symbols[i].id);
}

}  // namespace vla::text
