// Recording: what a world adds to the generic recorders (collect/) — which env settings and
// extra action spaces a dataset stores, the numbers it stores per expert action, and the
// world's own per-frame and per-episode extras (nav: depth in millimetres; tabletop: timestamps,
// annotations, the episode's sound track). World::recording() hands it out; the default is a
// plain episode (images, state, the expert's action values or text).
//
// Contract: a Recording is immutable and shared by threads, like its World. Every method that
// takes an `Env&` must be given an env its world made, in the state named by the method.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "vla/core/image.h"
#include "vla/core/observation.h"
#include "vla/sim/world.h"

namespace vla::sim {

// One labelled still of a frame dataset (seed 001's CSV + PNG).
struct StillFrame {
  std::string file_name;    // unique in its set, in the world's naming convention
  std::string instruction;  // the CSV's instruction column
  std::string label;        // its output column (nav: the JSON command)
  Image image;
  nlohmann::json facts;  // what decided the label (nav: category, distance_m, bearing_rad, visible)
};

struct FrameSetOptions {
  std::vector<std::string> targets;  // in recording order; empty = the world's frame-set order
  int frames = 0;  // over all targets, split evenly, in the world's proportions; 0 = default
  std::map<std::string, int> counts;  // per target and label category instead (the world's names)
  std::uint64_t seed = 0;
  bool held_out_instructions = false;
  std::map<std::string, double> settings;  // world-specific (nav: "rotate_from_m")
  EnvOptions env;
};

// A frame dataset's generator: placed by the world's privileged state, labelled by its rule.
class FrameSet {
 public:
  virtual ~FrameSet() = default;
  virtual int size() const = 0;  // the frames generate() emits
  // Emits every frame in order; each frame's draws come from the options' seed alone.
  virtual void generate(const std::function<void(StillFrame)>& emit) = 0;
};

// One scene of a scene-QA dataset: its picture and questions about it with their answers.
struct QaScene {
  Image image;
  std::vector<std::pair<std::string, std::string>> rows;  // (question, answer)
};

// Scene QA drawn from a world's privileged state.
class QaSource {
 public:
  virtual ~QaSource() = default;
  // `questions` rows about the scene drawn from `scene_seed`, from the held-out paraphrases when
  // asked (tabletop: also a held-out scene, one held-out kind-colour pair in it).
  virtual QaScene scene(std::uint64_t scene_seed, int questions, bool held_out) = 0;
};

// What a dataset stores for one expert action.
struct ActionLabel {
  std::vector<double> values;  // the episode's actions row
  std::string text;            // its action_texts row; "" for continuous interfaces
  // One row per Recording::extra_action_spaces(), in that order.
  std::vector<std::vector<double>> extra;
};

class Recording {
 public:
  virtual ~Recording() = default;

  // env_args["env_kwargs"]: the env settings that decide what `options` record, with the
  // world's defaults filled in. Default: none.
  virtual nlohmann::json env_kwargs(const EnvOptions& options) const;
  // The interface expert episodes are recorded in when nobody names one (nav: json, seed
  // 001's commands). Default: the world's first.
  virtual ActionInterface default_interface(const World& world) const;
  // The env_args key naming the recording's task list ("targets"; tabletop: "families").
  virtual std::string task_list_key() const { return "targets"; }
  // The optional cameras (CameraFeature::optional) a recording renders.
  virtual std::vector<std::string> extra_cameras() const { return {}; }
  // Whether obs.images[camera] is stored (nav stores its depth camera as millimetres instead).
  virtual bool stores_camera(const std::string& camera) const { return true; }
  // Action spaces stored beside the executed one (env_args["extra_action_spaces"]; the episode
  // stores them as "actions_<name>"), e.g. {"joint_delta", "ee_delta"}. Default: none.
  virtual std::vector<std::string> extra_action_spaces() const { return {}; }
  // Whether each frame's time (Observation::time_s) is stored.
  virtual bool stores_timestamps() const { return false; }

  // The label of the expert's `action` in `interface`, from the env in the state the action
  // was chosen in. Default: the action's values and text as they are.
  virtual ActionLabel label(const Env& env, ActionInterface interface, const Action& action) const;
  // The depth of the frame just observed, in millimetres (clamped to uint16); empty when the
  // world stores none.
  virtual std::vector<std::uint16_t> depth_mm(const Env& env) const { return {}; }
  // The episode's annotations (JSON text), from the env right after its reset; "" = none.
  virtual std::string annotations(const Env& env, std::uint64_t seed) const { return ""; }
  // The sound the episode made, from the env at its end; empty = none.
  virtual AudioClip episode_audio(const Env& env) const { return {}; }

  // The world's frame-dataset generator; nullptr when it has none. Throws vla::Error (invalid
  // argument) naming a bad option before anything is generated.
  virtual std::unique_ptr<FrameSet> frame_set(const FrameSetOptions& options) const {
    return nullptr;
  }
  // The settings of a scene-QA recording that decide its rows (stored with it), with the
  // world's defaults filled in; null when the world has no scene QA.
  virtual nlohmann::json qa_settings(const EnvOptions& options) const { return nullptr; }
  // Its scene source (makes the env); nullptr when the world has no scene QA.
  virtual std::unique_ptr<QaSource> qa_source(const EnvOptions& options) const { return nullptr; }
};

}  // namespace vla::sim
