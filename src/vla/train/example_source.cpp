#include "vla/train/example_source.h"

#include <algorithm>
#include <iterator>
#include <map>
#include <optional>

#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/data/episode_dataset.h"
#include "vla/data/frame_dataset.h"
#include "vla/data/motion_description.h"
#include "vla/data/qa_dataset.h"
#include "vla/data/split.h"
#include "vla/policy/thinking.h"
#include "vla/sim/registry.h"
#include "vla/train/annotation_source.h"
#include "vla/train/episode_cameras.h"

namespace vla::train {
namespace {

namespace fs = std::filesystem;

// The recorded action space motion descriptions are written from (tabletop episodes hold it).
constexpr const char* kMotionActions = "actions_ee_delta";

// Frame sets hold seed-001 text-command labels and do not name their world (a data/ format
// change still to do): their mirror is that of the first listed world taking text commands.
const sim::LabelMirror* text_command_mirror() {
  for (const auto& name : sim::world_names()) {
    const sim::World& w = sim::find_world(name);
    if (w.mirror() && w.features().takes(sim::ActionInterface::kJsonCommand)) return w.mirror();
  }
  return nullptr;
}

// One row of a CSV-with-images set (frames, qa), shared by both halves of the split.
struct ImageRow {
  std::string image, prompt, target;
};

class ImageRowSource : public ExampleSource {
 public:
  ImageRowSource(std::string kind, std::string path, fs::path image_dir,
                 std::shared_ptr<const std::vector<ImageRow>> rows, std::vector<std::size_t> idx,
                 std::string camera)
      : ExampleSource(std::move(kind), std::move(path)),
        image_dir_(std::move(image_dir)),
        rows_(std::move(rows)),
        idx_(std::move(idx)),
        camera_(std::move(camera)) {}
  std::size_t size() const override { return idx_.size(); }
  Example get(std::size_t i) const override {
    const ImageRow& r = (*rows_)[idx_[i]];
    Example e;
    Image img = to_rgb(read_png(image_dir_ / r.image));  // the policy takes RGB
    e.observation.images[camera_] = std::move(img);
    e.observation.instruction = r.prompt;
    e.text = r.target;
    return e;
  }
  bool mirror(Example& e) const override {
    if (kind() != "frames") return false;
    const sim::LabelMirror* mirror = text_command_mirror();
    if (!mirror) return false;
    std::optional<std::string> mirrored = mirror->mirror_command(e.text);
    if (!mirrored) return false;
    e.text = std::move(*mirrored);
    return true;
  }
  std::vector<std::string> texts() const override {
    std::vector<std::string> t;
    for (std::size_t i : idx_) {
      t.push_back((*rows_)[i].prompt);
      t.push_back((*rows_)[i].target);
    }
    return t;
  }

 private:
  fs::path image_dir_;
  std::shared_ptr<const std::vector<ImageRow>> rows_;
  std::vector<std::size_t> idx_;
  std::string camera_;
};

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

// Keeps only the cameras the policy reads (the loaded episodes stay in memory for the whole
// run) and checks that each of them is there, naming the one missing and those recorded.
void keep_policy_cameras(data::Episode& e, const std::vector<std::string>& cameras,
                         const std::string& where) {
  std::vector<std::string> recorded;
  if (!e.front.empty()) recorded.push_back("front");
  for (const auto& [name, frames] : e.cameras) {
    if (!frames.empty()) recorded.push_back(name);
  }
  for (const std::string& camera : cameras) {
    if (camera_frames(e, camera) == nullptr) {
      throw_bad_config(where + " has no camera '" + camera + "' (it records: " + joined(recorded) +
                       "); policy.cameras lists " + joined(cameras) +
                       " — name only recorded cameras, or record the dataset with that camera");
    }
  }
  auto listed = [&cameras](const std::string& name) {
    return std::find(cameras.begin(), cameras.end(), name) != cameras.end();
  };
  if (!listed("front")) std::vector<Image>().swap(e.front);
  for (auto it = e.cameras.begin(); it != e.cameras.end();) {
    it = listed(it->first) ? std::next(it) : e.cameras.erase(it);
  }
}

struct EpisodeStep {
  std::uint32_t episode, t;
};

// kind "episodes": the action chunk (or JSON command) at each step; kind "motion": the motion
// description of that chunk (data/motion_description.h) as text, for the language loss; kind
// "thought": the action chunk, its instruction followed by a response the episode's annotations
// give (policy/thinking.h: what a policy that thinks before it acts reads).
class EpisodeSource : public ExampleSource {
 public:
  EpisodeSource(std::string kind, std::string path,
                std::shared_ptr<const std::vector<data::Episode>> episodes,
                const std::vector<std::size_t>& episode_idx, SampleSpec spec)
      : ExampleSource(std::move(kind), std::move(path)),
        episodes_(std::move(episodes)),
        spec_(std::move(spec)) {
    if (this->kind() == "thought") thoughts_ = thought_instructions(episode_idx);
    for (std::size_t e : episode_idx) {
      for (std::size_t t = 0; t < (*episodes_)[e].num_samples(); ++t) {
        steps_.push_back({static_cast<std::uint32_t>(e), static_cast<std::uint32_t>(t)});
      }
    }
  }
  std::size_t size() const override { return steps_.size(); }
  Example get(std::size_t i) const override {
    const auto [ei, t] = steps_[i];
    const data::Episode& ep = (*episodes_)[ei];
    Example e;
    for (const std::string& camera : spec_.cameras) {
      e.observation.images[camera] = (*camera_frames(ep, camera))[t];  // checked at open
    }
    e.observation.state = ep.states[t];
    e.observation.instruction = ep.instruction;
    if (!thoughts_.empty()) {
      const std::vector<std::string>& options = thoughts_.at(ei);
      e.observation.instruction = options[t % options.size()];
    }
    if (spec_.audio_window_s > 0)
      e.observation.audio = data::audio_window(ep, t, spec_.audio_window_s);
    if (motion()) {
      e.text = motion_text(ep, t);
    } else if (spec_.continuous) {
      std::vector<double> unused;
      action_sample(i, e.actions, unused);
    } else {
      e.text = ep.action_texts[t];
    }
    return e;
  }
  bool action_sample(std::size_t i, std::vector<float>& chunk,
                     std::vector<double>& state) const override {
    if (!spec_.continuous || motion()) return false;
    const auto [ei, t] = steps_[i];
    const data::Episode& ep = (*episodes_)[ei];
    const auto h = static_cast<std::size_t>(spec_.chunk_size);
    const auto d = static_cast<std::size_t>(spec_.action_dim);
    chunk.assign(h * d, 0.0F);
    const std::size_t n = ep.actions.size();
    for (std::size_t k = 0; k < h; ++k) {
      std::size_t row = t + k;
      if (row >= n) {
        if (spec_.chunk_pad == "zero") break;  // the rest stays 0: the robot rests after the end
        row = n - 1;
      }
      for (std::size_t j = 0; j < d; ++j) chunk[k * d + j] = static_cast<float>(ep.actions[row][j]);
    }
    state = ep.states[t];
    return true;
  }
  std::vector<std::string> texts() const override {
    std::vector<std::string> out;
    std::vector<bool> seen(episodes_->size(), false);
    for (const auto& s : steps_) {
      const auto& ep = (*episodes_)[s.episode];
      if (!seen[s.episode]) {
        out.push_back(ep.instruction);
        if (!thoughts_.empty()) {
          for (const std::string& t : thoughts_.at(s.episode)) out.push_back(t);
        }
      }
      seen[s.episode] = true;
      if (motion()) {
        out.push_back(motion_text(ep, s.t));
      } else if (!spec_.continuous) {
        out.push_back(ep.action_texts[s.t]);
      }
    }
    return out;
  }

 private:
  bool motion() const { return kind() == "motion"; }
  // Per episode (by index into episodes_): "<prompt> <response>" of its rewrite and context
  // annotations; an episode without them is refused, naming it.
  std::map<std::size_t, std::vector<std::string>> thought_instructions(
      const std::vector<std::size_t>& episode_idx) const {
    std::map<std::size_t, std::vector<std::string>> out;
    for (std::size_t e : episode_idx) {
      const std::string where = "data: episode " + std::to_string(e) + " of '" + path() + "'";
      std::vector<std::string>& options = out[e];
      for (const AnnotationRow& r : annotation_rows((*episodes_)[e], e, where)) {
        if (r.type == "rewrite" || r.type == "context") {
          options.push_back(policy::with_thought(r.prompt, r.answer));
        }
      }
      if (options.empty()) {
        throw_bad_config(where +
                         " has no rewritten command or context annotation (data kind "
                         "'thought' reads the VLA-IT annotations the tabletop recorder writes)");
      }
    }
    return out;
  }
  std::string motion_text(const data::Episode& ep, std::size_t t) const {
    return data::describe_motion(ep.extra_actions.at(kMotionActions), t,
                                 static_cast<std::size_t>(spec_.chunk_size));
  }

  std::shared_ptr<const std::vector<data::Episode>> episodes_;
  SampleSpec spec_;
  std::vector<EpisodeStep> steps_;
  std::map<std::size_t, std::vector<std::string>> thoughts_;  // kind "thought" only
};

void require_dir(const fs::path& dir, const std::string& kind) {
  if (!fs::is_directory(dir)) {
    throw_io("data: " + kind + " dataset directory '" + dir.string() +
             "' does not exist (record one with `vla record`)");
  }
}

SplitSources image_rows(const std::string& kind, const DataSourceConfig& source,
                        const DataConfig& data, const SampleSpec& spec, std::vector<ImageRow> rows,
                        const fs::path& csv) {
  const std::string camera = spec.cameras.empty() ? "front" : spec.cameras[0];
  const fs::path image_dir = fs::path(source.path) / data::kFrameImageDir;
  if (rows.empty()) throw_bad_file(csv.string() + ": no rows (the dataset is empty)");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!fs::exists(image_dir / rows[i].image)) {
      throw_bad_file(csv.string() + " row " + std::to_string(i + 2) + ": image '" +
                     (image_dir / rows[i].image).string() + "' does not exist");
    }
  }
  // The split unit is the image: a QA set asks several questions about one scene, and none of
  // them may train while another is tested. (Frame sets have one row per image.)
  std::map<std::string, std::size_t> unit_of;
  std::vector<std::size_t> row_unit;
  for (const auto& r : rows) {
    row_unit.push_back(unit_of.emplace(r.image, unit_of.size()).first->second);
  }
  const vla::data::Split split =
      vla::data::split_indices(unit_of.size(), data.test_fraction, data.split_seed);
  std::vector<bool> is_test(unit_of.size(), false);
  for (std::size_t u : split.test) is_test[u] = true;
  std::vector<std::size_t> train_rows, test_rows;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    (is_test[row_unit[i]] ? test_rows : train_rows).push_back(i);
  }
  auto shared = std::make_shared<const std::vector<ImageRow>>(std::move(rows));
  SplitSources out;
  out.units = unit_of.size();
  out.train =
      std::make_shared<ImageRowSource>(kind, source.path, image_dir, shared, train_rows, camera);
  out.test =
      std::make_shared<ImageRowSource>(kind, source.path, image_dir, shared, test_rows, camera);
  return out;
}

// A frame or QA set holds one image per row: it cannot fill several cameras.
void require_one_camera(const std::string& kind, const DataSourceConfig& source,
                        const SampleSpec& spec) {
  if (spec.cameras.size() <= 1) return;
  throw_bad_config("data source '" + source.path + "' is a " + kind +
                   " set, one image per row, but policy.cameras lists " +
                   std::to_string(spec.cameras.size()) + " cameras (" + joined(spec.cameras) +
                   "); " + kind +
                   " sets train single-camera policies only — use episodes datasets (which "
                   "record every camera) for several");
}

}  // namespace

SplitSources open_source(const DataSourceConfig& source, const DataConfig& data,
                         const SampleSpec& spec) {
  const fs::path dir(source.path);
  if (source.kind == "frames") {
    require_dir(dir, "frames");
    require_one_camera("frames", source, spec);
    if (spec.continuous) {
      throw_bad_config("data source '" + source.path +
                       "' is a frame set (JSON command labels); it needs policy.head: json");
    }
    const fs::path csv = dir / data::kFrameCsvName;
    if (!fs::exists(csv)) throw_bad_file("data: frame set '" + source.path + "' has no labels.csv");
    std::vector<ImageRow> rows;
    for (auto& r : data::read_frame_csv(csv)) {
      rows.push_back({std::move(r.image_file_name), std::move(r.instruction), std::move(r.output)});
    }
    return image_rows("frames", source, data, spec, std::move(rows), csv);
  }
  if (source.kind == "qa") {
    require_dir(dir, "qa");
    require_one_camera("qa", source, spec);
    const fs::path csv = dir / data::kQaCsvName;
    if (!fs::exists(csv)) {
      throw_bad_file("data: QA set '" + source.path + "' has no " + data::kQaCsvName);
    }
    std::vector<ImageRow> rows;
    for (auto& r : data::read_qa_csv(csv)) {
      rows.push_back({std::move(r.image_file_name), std::move(r.question), std::move(r.answer)});
    }
    return image_rows("qa", source, data, spec, std::move(rows), csv);
  }
  if (source.kind != "episodes" && source.kind != "motion" && source.kind != "annotations" &&
      source.kind != "thought" && source.kind != "stills") {
    throw_bad_config("data kind '" + source.kind + "' is unknown");
  }
  const bool motion = source.kind == "motion";
  require_dir(dir, source.kind);
  data::EpisodeReader reader(dir);
  if (reader.size() == 0) throw_bad_file("data: episode set '" + source.path + "' is empty");
  auto episodes = std::make_shared<std::vector<data::Episode>>();
  for (int i = 0; i < reader.size(); ++i) {
    data::Episode e = reader.read(i);
    std::vector<std::vector<std::uint16_t>>().swap(e.depth_mm);  // not a policy input
    const std::string where = "data: episode " + std::to_string(i) + " of '" + source.path + "'";
    if (e.num_samples() == 0) throw_bad_file(where + " has no steps");
    keep_policy_cameras(e, spec.cameras, where);
    if (source.kind == "annotations") {
      // checked below, over the whole set
    } else if (motion) {
      const auto found = e.extra_actions.find(kMotionActions);
      if (found == e.extra_actions.end() || found->second.size() != e.num_samples()) {
        throw_bad_config(where + " has no " + kMotionActions +
                         " rows, which motion descriptions are written from (data kind "
                         "'motion' needs an arm episode set: vla record --task tabletop)");
      }
    } else if (spec.continuous) {
      if (static_cast<std::int64_t>(e.actions[0].size()) != spec.action_dim) {
        throw_bad_config(where + " has " + std::to_string(e.actions[0].size()) +
                         "-D actions (interface " + e.action_interface +
                         ") but policy.action_dim is " + std::to_string(spec.action_dim));
      }
    } else if (e.action_texts.size() != e.num_samples()) {
      throw_bad_config(where + " has no JSON command texts (interface " + e.action_interface +
                       "); a json head needs episodes recorded with --interface json");
    }
    episodes->push_back(std::move(e));
  }
  const vla::data::Split split =
      vla::data::split_indices(episodes->size(), data.test_fraction, data.split_seed);
  std::shared_ptr<const std::vector<data::Episode>> shared = episodes;
  SplitSources out;
  out.units = shared->size();
  if (source.kind == "annotations") {
    out.train = make_annotation_source(source.path, shared, split.train, spec);
    out.test = make_annotation_source(source.path, shared, split.test, spec);
    if (out.train->size() == 0) {
      throw_bad_config("data: episode set '" + source.path +
                       "' holds no annotations (data kind 'annotations' reads the VLA-IT "
                       "annotations the tabletop recorder writes: vla record --task tabletop)");
    }
    return out;
  }
  out.train = std::make_shared<EpisodeSource>(source.kind, source.path, shared, split.train, spec);
  out.test = std::make_shared<EpisodeSource>(source.kind, source.path, shared, split.test, spec);
  return out;
}

}  // namespace vla::train
