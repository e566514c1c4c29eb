#include "vla/train/param_patterns.h"

#include <regex>

#include "vla/core/error.h"

namespace vla::train {
namespace {

bool glob_match(const char* p, const char* s) {
  // Iterative glob with single-star backtracking: linear enough for parameter names.
  const char* star = nullptr;
  const char* retry = nullptr;
  while (*s != '\0') {
    if (*p == '*') {
      star = p++;
      retry = s;
    } else if (*p == '?' || *p == *s) {
      ++p;
      ++s;
    } else if (star != nullptr) {
      p = star + 1;
      s = ++retry;
    } else {
      return false;
    }
  }
  while (*p == '*') ++p;
  return *p == '\0';
}

}  // namespace

bool matches_pattern(const std::string& name, const std::string& pattern) {
  if (pattern.rfind("re:", 0) == 0) {
    try {
      return std::regex_search(name, std::regex(pattern.substr(3), std::regex::ECMAScript));
    } catch (const std::regex_error& e) {
      throw_bad_config("trainable pattern '" + pattern + "' is not a valid regex: " + e.what());
    }
  }
  if (pattern.find_first_of("*?") != std::string::npos) {
    return glob_match(pattern.c_str(), name.c_str());
  }
  return name == pattern || name.rfind(pattern + ".", 0) == 0;
}

std::vector<std::string> select_names(const std::vector<std::string>& names,
                                      const std::vector<std::string>& patterns,
                                      const std::string& key) {
  if (patterns.empty()) return names;
  std::vector<bool> used(patterns.size(), false);
  std::vector<std::string> out;
  for (const auto& n : names) {
    bool hit = false;
    for (std::size_t i = 0; i < patterns.size(); ++i) {
      if (matches_pattern(n, patterns[i])) {
        used[i] = true;
        hit = true;
      }
    }
    if (hit) out.push_back(n);
  }
  for (std::size_t i = 0; i < patterns.size(); ++i) {
    if (!used[i]) {
      std::string examples;
      for (std::size_t j = 0; j < names.size() && j < 6; ++j) examples += " " + names[j];
      throw_bad_config(key + "[" + std::to_string(i) + "] = '" + patterns[i] +
                       "' matches no parameter (names look like:" + examples + " …)");
    }
  }
  return out;
}

}  // namespace vla::train
