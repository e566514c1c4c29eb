// Minimal RFC 4180 CSV: fields with commas, quotes or line breaks are quoted, quotes doubled.
#pragma once

#include <string>
#include <vector>

namespace vla::data {

std::string csv_escape(const std::string& field);
std::string csv_row(const std::vector<std::string>& fields);  // ends with "\n"
// Parses a whole document into rows of fields. Throws vla::Error (bad file) on an unterminated
// quote, naming `source`.
std::vector<std::vector<std::string>> parse_csv(const std::string& text, const std::string& source);

}  // namespace vla::data
