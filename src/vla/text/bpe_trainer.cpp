#include "vla/text/bpe_trainer.h"

#include <algorithm>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <queue>
#include <set>
#include <tuple>
#include <unordered_map>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/text/added_vocabulary.h"
#include "vla/text/byte_level.h"
#include "vla/text/normalizer.h"
#include "vla/text/pre_tokenizer.h"
#include "vla/text/regex.h"
#include "vla/text/utf8.h"

namespace vla::text {
namespace {

using nlohmann::ordered_json;
using PairKey = std::uint64_t;

PairKey pair_key(int left, int right) {
  return (static_cast<PairKey>(static_cast<std::uint32_t>(left)) << 32) |
         static_cast<std::uint32_t>(right);
}
int left_of(PairKey key) {
  return static_cast<int>(key >> 32);
}
int right_of(PairKey key) {
  return static_cast<int>(key & 0xFFFFFFFFu);
}

ordered_json byte_level_step() {
  return {{"type", "ByteLevel"},
          {"add_prefix_space", false},
          {"trim_offsets", false},
          {"use_regex", false}};
}

ordered_json pre_tokenizer_json(const BpeTrainerConfig& config) {
  return {{"type", "Sequence"},
          {"pretokenizers",
           {{{"type", "Split"},
             {"pattern", {{"Regex", config.split_pattern}}},
             {"behavior", "Isolated"},
             {"invert", false}},
            byte_level_step()}}};
}

struct Word {
  std::vector<int> symbols;
  std::int64_t count;
};

// Counts every pre-tokenized word of the corpus, in the byte-level alphabet, exactly as
// HfTokenizer will split text at encode time.
std::unordered_map<std::string, std::int64_t> count_words(const std::vector<std::string>& corpus,
                                                          const BpeTrainerConfig& config) {
  const json_fields::Where where{"bpe trainer", "pre_tokenizer"};
  const auto pre_tokenizer =
      make_pre_tokenizer(nlohmann::json::parse(pre_tokenizer_json(config).dump()), where);
  std::vector<AddedToken> specials;
  for (const auto& s : config.special_tokens) specials.push_back({0, s, true});
  const AddedVocabulary added(std::move(specials));

  std::unordered_map<std::string, std::int64_t> counts;
  std::vector<std::string> pieces;
  const auto count_section = [&](std::string_view section) {
    for (const auto& run : split_utf8_runs(section)) {
      if (!run.valid) {
        std::string raw(run.bytes);
        pre_tokenizer->map_raw_bytes(raw);
        ++counts[raw];
        continue;
      }
      std::string text =
          config.nfc ? unicode_normalize(run.bytes, NormalForm::kNfc) : std::string(run.bytes);
      pieces.clear();
      pieces.push_back(std::move(text));
      pre_tokenizer->split(pieces, run.bytes.data() == section.data());
      for (auto& piece : pieces) ++counts[piece];
    }
  };
  for (const auto& document : corpus) {
    std::size_t pos = 0;
    for (const auto& match : added.find(document, true)) {
      count_section(std::string_view(document).substr(pos, match.begin - pos));
      pos = match.end;
    }
    count_section(std::string_view(document).substr(pos));
  }
  return counts;
}

}  // namespace

void BpeTrainerConfig::validate() const {
  std::set<std::string> seen;
  for (const auto& token : special_tokens) {
    if (token.empty())
      throw_invalid_argument("bpe trainer: special_tokens must not contain an empty string");
    if (!seen.insert(token).second)
      throw_invalid_argument("bpe trainer: special token '" + token + "' is listed twice");
  }
  if (vocab_size < 256 + special_tokens.size()) {
    throw_invalid_argument("bpe trainer: vocab_size " + std::to_string(vocab_size) +
                           " is smaller than the 256 byte tokens plus " +
                           std::to_string(special_tokens.size()) + " special tokens");
  }
  if (min_frequency < 1) throw_invalid_argument("bpe trainer: min_frequency must be at least 1");
  Regex(split_pattern, "bpe trainer: split_pattern");  // throws when it does not compile
}

std::string train_bpe_tokenizer_json(const std::vector<std::string>& corpus,
                                     const BpeTrainerConfig& config) {
  config.validate();

  // Ids: special tokens, then the 256 byte-level characters in byte order, then merges.
  std::vector<std::string> tokens(config.special_tokens);
  std::unordered_map<std::string, int> id_of;
  for (std::size_t i = 0; i < tokens.size(); ++i) id_of[tokens[i]] = static_cast<int>(i);
  std::unordered_map<std::string, int> char_id;
  for (int b = 0; b < 256; ++b) {
    const std::string ch(byte_level_char(static_cast<unsigned char>(b)));
    char_id[ch] = static_cast<int>(tokens.size());
    id_of[ch] = static_cast<int>(tokens.size());
    tokens.push_back(ch);
  }

  // Words in a fixed order (sorted) so that training is deterministic.
  const auto counts = count_words(corpus, config);
  std::vector<std::pair<std::string, std::int64_t>> sorted(counts.begin(), counts.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<Word> words;
  words.reserve(sorted.size());
  for (const auto& [text, count] : sorted) {
    Word word{{}, count};
    for (std::size_t pos = 0; pos < text.size();) {
      const std::size_t n = utf8_char_length(text, pos);
      word.symbols.push_back(char_id.at(text.substr(pos, n)));
      pos += n;
    }
    words.push_back(std::move(word));
  }

  std::unordered_map<PairKey, std::int64_t> pair_count;
  std::unordered_map<PairKey, std::vector<int>> pair_words;  // may repeat a word; deduped on use
  for (int w = 0; w < static_cast<int>(words.size()); ++w) {
    const auto& s = words[w].symbols;
    for (std::size_t i = 0; i + 1 < s.size(); ++i) {
      const PairKey key = pair_key(s[i], s[i + 1]);
      pair_count[key] += words[w].count;
      pair_words[key].push_back(w);
    }
  }
  // Max-heap on count, then the lower pair of ids; entries go stale and are re-checked on pop.
  using Entry = std::tuple<std::int64_t, std::int64_t, PairKey>;  // count, -key, key
  std::priority_queue<Entry> heap;
  for (const auto& [key, count] : pair_count)
    heap.emplace(count, -static_cast<std::int64_t>(key), key);

  std::vector<std::pair<int, int>> merges;
  std::vector<int> visited(words.size(), -1);
  std::unordered_map<PairKey, std::int64_t> delta;
  while (tokens.size() < config.vocab_size && !heap.empty()) {
    const auto [count, unused, key] = heap.top();
    heap.pop();
    const auto current = pair_count.find(key);
    const std::int64_t now = current == pair_count.end() ? 0 : current->second;
    if (now != count) {
      if (now > 0) heap.emplace(now, -static_cast<std::int64_t>(key), key);
      continue;
    }
    if (count < static_cast<std::int64_t>(config.min_frequency)) break;

    const int left = left_of(key), right = right_of(key);
    const std::string merged = tokens[left] + tokens[right];
    int merged_id;
    if (const auto it = id_of.find(merged); it != id_of.end()) {
      merged_id = it->second;  // another pair already spelled this token
    } else {
      merged_id = static_cast<int>(tokens.size());
      tokens.push_back(merged);
      id_of[merged] = merged_id;
    }
    const int merge_index = static_cast<int>(merges.size());
    merges.emplace_back(left, right);

    // Rewrite each word holding the pair; apply the change of its pair multiset times its count.
    delta.clear();
    const std::vector<int> holders = std::move(pair_words[key]);
    pair_words.erase(key);
    for (int w : holders) {
      if (visited[w] == merge_index) continue;
      visited[w] = merge_index;
      auto& s = words[w].symbols;
      const std::int64_t c = words[w].count;
      for (std::size_t i = 0; i + 1 < s.size(); ++i) delta[pair_key(s[i], s[i + 1])] -= c;
      std::vector<int> rewritten;
      rewritten.reserve(s.size());
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (i + 1 < s.size() && s[i] == left && s[i + 1] == right) {
          rewritten.push_back(merged_id);
          ++i;
        } else {
          rewritten.push_back(s[i]);
        }
      }
      s = std::move(rewritten);
      for (std::size_t i = 0; i + 1 < s.size(); ++i) {
        const PairKey k = pair_key(s[i], s[i + 1]);
        delta[k] += c;
        if (s[i] == merged_id || s[i + 1] == merged_id) pair_words[k].push_back(w);
      }
    }
    for (const auto& [k, d] : delta) {
      if (d == 0) continue;
      const std::int64_t updated = (pair_count[k] += d);
      if (updated <= 0) {
        pair_count.erase(k);
      } else if (d > 0) {
        heap.emplace(updated, -static_cast<std::int64_t>(k), k);
      }
    }
  }

  ordered_json added = ordered_json::array();
  for (std::size_t i = 0; i < config.special_tokens.size(); ++i) {
    added.push_back({{"id", i},
                     {"content", config.special_tokens[i]},
                     {"single_word", false},
                     {"lstrip", false},
                     {"rstrip", false},
                     {"normalized", false},
                     {"special", true}});
  }
  ordered_json vocab = ordered_json::object();
  for (std::size_t id = 0; id < tokens.size(); ++id) vocab[tokens[id]] = id;
  ordered_json merge_list = ordered_json::array();
  for (const auto& [l, r] : merges) merge_list.push_back({tokens[l], tokens[r]});

  ordered_json root;
  root["version"] = "1.0";
  root["truncation"] = nullptr;
  root["padding"] = nullptr;
  root["added_tokens"] = std::move(added);
  root["normalizer"] = config.nfc ? ordered_json{{"type", "NFC"}} : ordered_json();
  root["pre_tokenizer"] = pre_tokenizer_json(config);
  root["post_processor"] = nullptr;
  root["decoder"] = byte_level_step();
  root["model"] = {{"type", "BPE"},
                   {"dropout", nullptr},
                   {"unk_token", nullptr},
                   {"continuing_subword_prefix", ""},
                   {"end_of_word_suffix", ""},
                   {"fuse_unk", false},
                   {"byte_fallback", false},
                   {"ignore_merges", false},
                   {"vocab", std::move(vocab)},
                   {"merges", std::move(merge_list)}};
  return root.dump(1) + "\n";
}

void train_bpe_tokenizer(const std::vector<std::string>& corpus, const BpeTrainerConfig& config,
                         const std::filesystem::path& path) {
  write_file_atomic(path, train_bpe_tokenizer_json(corpus, config));
}

}  // namespace vla::text
