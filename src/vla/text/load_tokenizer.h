// load_tokenizer: opens whichever tokenizer file a checkpoint carries, by its contents — a
// Hugging Face tokenizer.json (plain or gzip-compressed) or a SentencePiece .model.
#pragma once

#include <filesystem>
#include <memory>

#include "vla/text/tokenizer.h"

namespace vla::text {

// kIo when unreadable; kBadFile when it is neither format (the message says what was tried).
std::unique_ptr<Tokenizer> load_tokenizer(const std::filesystem::path& path);

}  // namespace vla::text
