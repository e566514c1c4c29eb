#include "vla/collect/qa_recorder.h"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/collect/recording_settings.h"
#include "vla/core/error.h"
#include "vla/core/file_append.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/rng.h"
#include "vla/sim/recording.h"

namespace vla::collect {
namespace {

namespace fs = std::filesystem;
using data::kQaCsvHeader;
using data::kQaCsvName;
using data::kQaImageDir;
using data::kQaRecordingName;
using data::QaRecord;

// The recorder's settings and the world's (image size, camera, labelling band).
nlohmann::json recording_json(const sim::World& world, const QaRecorderOptions& o) {
  nlohmann::json j = {{"format", "libvla-qa-1"},
                      {"world", world.name()},
                      {"seed", o.seed},
                      {"questions_per_image", o.questions_per_image},
                      {"held_out_questions", o.held_out_questions}};
  j.update(world.recording().qa_settings(o.env));
  return j;
}

// A resumed run must draw rows from the same options, or the file would mix two datasets.
void check_or_write_recording(const fs::path& dir, const nlohmann::json& wanted) {
  const fs::path path = dir / kQaRecordingName;
  if (!fs::exists(path)) {
    if (fs::exists(dir / kQaCsvName)) {
      throw_bad_file((dir / kQaCsvName).string() + " exists without " + kQaRecordingName +
                     "; record into an empty folder");
    }
    write_file_atomic(path, wanted.dump(2) + "\n");
    return;
  }
  nlohmann::json found;
  try {
    found = nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw_bad_file(path.string() + ": not valid JSON: " + e.what());
  }
  check_same_settings(dir, found, wanted);
}

// Drops a torn last line (a crash mid-append) and returns the complete rows.
std::vector<QaRecord> open_rows(const fs::path& csv) {
  if (!fs::exists(csv) || fs::file_size(csv) == 0) {
    write_file_atomic(csv, std::string(kQaCsvHeader) + "\n");
    return {};
  }
  const std::string text = read_file(csv);
  const std::size_t last_newline = text.rfind('\n');
  if (last_newline == std::string::npos) {  // the header itself was torn
    write_file_atomic(csv, std::string(kQaCsvHeader) + "\n");
    return {};
  }
  if (last_newline + 1 != text.size()) fs::resize_file(csv, last_newline + 1);
  return data::read_qa_csv(csv);
}

}  // namespace

void QaRecorderOptions::validate() const {
  if (examples < 0) throw_bad_config("qa recorder: examples must be >= 0");
  if (questions_per_image < 1 || questions_per_image > 16) {
    throw_bad_config("qa recorder: questions_per_image must be in [1, 16]");
  }
  if (!env.render) throw_bad_config("qa recorder: env.render must be true (rows need images)");
}

int record_qa_dataset(const fs::path& dir, const sim::World& world,
                      const QaRecorderOptions& options) {
  options.validate();
  if (world.recording().qa_settings(options.env).is_null()) {
    throw_invalid_argument("the " + world.name() + " world has no scene QA");
  }
  const nlohmann::json wanted = recording_json(world, options);  // checks the env settings
  fs::create_directories(dir / kQaImageDir);
  check_or_write_recording(dir, wanted);
  const fs::path csv = dir / kQaCsvName;
  const std::vector<QaRecord> existing = open_rows(csv);
  const int q = options.questions_per_image;
  for (std::size_t i = 0; i < existing.size(); ++i) {
    const std::string expected = data::qa_image_name(static_cast<int>(i) / q);
    if (existing[i].image_file_name != expected) {
      throw_bad_file(csv.string() + ":" + std::to_string(i + 2) + ": image_file_name '" +
                     existing[i].image_file_name + "', expected '" + expected +
                     "' (rows must be in recording order)");
    }
  }
  int rows = static_cast<int>(existing.size());
  if (rows >= options.examples) return rows;

  const std::unique_ptr<sim::QaSource> source = world.recording().qa_source(options.env);
  for (int scene = rows / q; rows < options.examples; ++scene) {
    const std::uint64_t scene_seed = mix_seed(options.seed, static_cast<std::uint64_t>(scene));
    const sim::QaScene drawn = source->scene(scene_seed, q, options.held_out_questions);
    if (drawn.rows.size() != static_cast<std::size_t>(q)) {
      throw Error(ErrorCategory::kInternal, "the " + world.name() + " world drew " +
                                                std::to_string(drawn.rows.size()) +
                                                " QA rows for a scene, not " + std::to_string(q));
    }
    const std::string image = data::qa_image_name(scene);
    // The image first: a row on disk always has its image.
    write_png(dir / kQaImageDir / image, drawn.image);
    std::string text;
    for (int k = rows - scene * q; k < q && scene * q + k < options.examples; ++k) {
      const QaRecord r{image, drawn.rows[static_cast<std::size_t>(k)].first,
                       drawn.rows[static_cast<std::size_t>(k)].second};
      text += data::qa_csv_line(r, static_cast<std::size_t>(scene * q + k));
      ++rows;
    }
    append_file_durably(csv, text);  // on disk before the next scene starts
    if (options.progress) options.progress(rows, options.examples);
  }
  return rows;
}

}  // namespace vla::collect
