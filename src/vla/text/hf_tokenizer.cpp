#include "vla/text/hf_tokenizer.h"

#include <algorithm>

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/text/gzip.h"
#include "vla/text/utf8.h"

namespace vla::text {
namespace {

using json_fields::Where;
using nlohmann::json;
namespace jf = json_fields;

std::vector<AddedToken> parse_added_tokens(const json& root, const Where& root_at) {
  std::vector<AddedToken> tokens;
  const json* list = jf::optional(root, "added_tokens");
  if (list == nullptr) return tokens;
  const Where at = root_at.field("added_tokens");
  jf::require_array(*list, at);
  for (std::size_t i = 0; i < list->size(); ++i) {
    const Where item_at = at.index(i);
    const json& item = jf::require_object((*list)[i], item_at);
    AddedToken token;
    const long long id = jf::require_integer(jf::require(item, "id", item_at), item_at.field("id"));
    if (id < 0 || id > INT32_MAX - 1) jf::fail(item_at.field("id"), "is not a valid token id");
    token.id = static_cast<TokenId>(id);
    token.content =
        jf::require_string(jf::require(item, "content", item_at), item_at.field("content"));
    if (token.content.empty()) jf::fail(item_at.field("content"), "must not be empty");
    token.special = jf::bool_or(item, "special", false, item_at);
    token.lstrip = jf::bool_or(item, "lstrip", false, item_at);
    token.rstrip = jf::bool_or(item, "rstrip", false, item_at);
    token.single_word = jf::bool_or(item, "single_word", false, item_at);
    token.normalized = jf::bool_or(item, "normalized", !token.special, item_at);
    tokens.push_back(std::move(token));
  }
  return tokens;
}

}  // namespace

std::unique_ptr<HfTokenizer> HfTokenizer::load(const std::filesystem::path& path) {
  std::string bytes = read_file(path);
  if (is_gzip(bytes)) bytes = gunzip(bytes, path.string());
  return from_json(bytes, path.string());
}

std::unique_ptr<HfTokenizer> HfTokenizer::from_json(std::string_view json_text,
                                                    std::string source) {
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw_bad_file(source + ": not valid JSON (" + e.what() + ")");
  }
  const Where at{std::move(source), ""};
  jf::require_object(root, at);

  std::unique_ptr<HfTokenizer> tokenizer(new HfTokenizer());
  tokenizer->model_ = BpeModel::from_json(jf::require(root, "model", at), at.field("model"));
  tokenizer->normalizer_ =
      make_normalizer(root.value("normalizer", json()), at.field("normalizer"));
  tokenizer->pre_tokenizer_ =
      make_pre_tokenizer(root.value("pre_tokenizer", json()), at.field("pre_tokenizer"));
  tokenizer->decoder_ = make_decoder(root.value("decoder", json()), at.field("decoder"));
  tokenizer->added_ = AddedVocabulary(parse_added_tokens(root, at));

  tokenizer->vocab_size_ = tokenizer->model_->id_bound();
  for (const auto& token : tokenizer->added_.tokens()) {
    tokenizer->vocab_size_ =
        std::max(tokenizer->vocab_size_, static_cast<std::size_t>(token.id) + 1);
  }
  return tokenizer;
}

std::vector<TokenId> HfTokenizer::encode(std::string_view text, bool parse_special) const {
  std::vector<TokenId> ids;
  ids.reserve(text.size() / 3 + 1);
  std::size_t pos = 0;
  for (const auto& match : added_.find(text, parse_special)) {
    encode_section(text.substr(pos, match.begin - pos), pos == 0, ids);
    ids.push_back(match.token->id);
    pos = match.end;
  }
  encode_section(text.substr(pos), pos == 0, ids);
  return ids;
}

void HfTokenizer::encode_section(std::string_view section, bool at_start,
                                 std::vector<TokenId>& out) const {
  std::vector<std::string> pieces;
  for (const auto& run : split_utf8_runs(section)) {
    const bool first = at_start && run.bytes.data() == section.data();
    if (!run.valid) {
      std::string raw(run.bytes);
      if (pre_tokenizer_) pre_tokenizer_->map_raw_bytes(raw);
      model_->encode_word(raw, out);
      continue;
    }
    std::string text(run.bytes);
    if (normalizer_) text = normalizer_->normalize(std::move(text));
    if (text.empty()) continue;
    pieces.clear();
    pieces.push_back(std::move(text));
    if (pre_tokenizer_) pre_tokenizer_->split(pieces, first);
    for (const auto& word : pieces) model_->encode_word(word, out);
  }
}

const std::string& HfTokenizer::token_string(TokenId id) const {
  if (const AddedToken* added = added_.by_id(id)) return added->content;
  if (const std::string* token = model_->id_to_token(id)) return *token;
  throw_invalid_argument("token id " + std::to_string(id) + " is not in the vocabulary (size " +
                         std::to_string(vocab_size_) + ")");
}

std::string HfTokenizer::decode(const std::vector<TokenId>& ids) const {
  std::vector<std::string> tokens;
  tokens.reserve(ids.size());
  for (TokenId id : ids) tokens.push_back(token_string(id));
  if (decoder_) decoder_->decode_chain(tokens, true);
  std::string text;
  for (const auto& t : tokens) text += t;
  return text;
}

std::string HfTokenizer::token_text(TokenId id) const {
  std::vector<std::string> tokens{token_string(id)};
  if (decoder_ && !added_.by_id(id)) decoder_->decode_chain(tokens, false);
  std::string text;
  for (const auto& t : tokens) text += t;
  return text;
}

std::optional<TokenId> HfTokenizer::token_to_id(std::string_view token) const {
  if (const AddedToken* added = added_.by_content(token)) return added->id;
  return model_->token_to_id(token);
}

}  // namespace vla::text
