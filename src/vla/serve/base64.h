// Base64 (RFC 4648, standard alphabet, '=' padding) for images carried in JSON request bodies.
// Decoding is strict about the alphabet but tolerates missing padding and ASCII white space
// (line-wrapped encoders); a "data:image/png;base64," prefix is accepted and skipped.
#pragma once

#include <string>
#include <string_view>

namespace vla::serve {

std::string base64_encode(std::string_view bytes);
// Throws vla::Error (invalid argument) naming `what` when the text is not base64.
std::string base64_decode(std::string_view text, std::string_view what = "base64 text");

}  // namespace vla::serve
