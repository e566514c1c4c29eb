#include "vla/train/jsonl_resume.h"

#include <sstream>

#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::train {

void rewrite_kept_jsonl(const std::filesystem::path& path, const std::string& key,
                        std::int64_t keep_through,
                        const std::function<void(const nlohmann::json&)>& keep) {
  std::string kept;
  if (std::filesystem::exists(path)) {
    std::istringstream in(read_file(path));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (line.empty()) continue;
      try {
        const nlohmann::json j = nlohmann::json::parse(line);
        if (j.value(key, std::int64_t{0}) > keep_through) continue;
        keep(j);
      } catch (const nlohmann::json::exception& e) {
        if (in.peek() == EOF) break;  // a torn last line from a crash is expected
        throw_bad_file(path.string() + " line " + std::to_string(n) + ": " + e.what());
      }
      kept += line + "\n";
    }
  }
  write_file_atomic(path, kept);
}

}  // namespace vla::train
