#include "vla/text/load_tokenizer.h"

#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/text/gzip.h"
#include "vla/text/hf_tokenizer.h"
#include "vla/text/sentencepiece_tokenizer.h"

namespace vla::text {

std::unique_ptr<Tokenizer> load_tokenizer(const std::filesystem::path& path) {
  std::string bytes = read_file(path);
  if (is_gzip(bytes)) bytes = gunzip(bytes, path.string());
  const auto first = bytes.find_first_not_of(" \t\r\n");
  // A JSON document starts with '{'; a serialized ModelProto starts with a protobuf field tag.
  if (first != std::string::npos && bytes[first] == '{')
    return HfTokenizer::from_json(bytes, path.string());
  try {
    return SentencePieceTokenizer::from_serialized(bytes, path.string());
  } catch (const Error&) {
    throw_bad_file(path.string() +
                   ": neither a tokenizer.json (no JSON object) nor a SentencePiece model");
  }
}

}  // namespace vla::text
