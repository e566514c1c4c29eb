// Transparent gzip for tokenizer files: a tokenizer.json may be stored compressed
// (tokenizer.json.gz), which keeps large vocabularies small in a repository or checkpoint.
#pragma once

#include <string>
#include <string_view>

namespace vla::text {

// True when `bytes` start with the gzip magic number.
bool is_gzip(std::string_view bytes);

// Inflates a gzip (or zlib) stream; throws vla::Error (kBadFile) naming `what` when it is
// corrupt or truncated.
std::string gunzip(std::string_view bytes, std::string_view what);

}  // namespace vla::text
