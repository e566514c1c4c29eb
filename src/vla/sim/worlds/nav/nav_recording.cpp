#include "vla/sim/worlds/nav/nav_recording.h"

#include <algorithm>
#include <cmath>

#include "vla/core/error.h"
#include "vla/core/json_command.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/nav/frame_set.h"
#include "vla/sim/worlds/nav/nav_env.h"
#include "vla/sim/worlds/nav/nav_expert.h"
#include "vla/sim/worlds/nav/nav_options.h"
#include "vla/sim/worlds/nav/scene_qa.h"

namespace vla::sim::nav {
namespace {

// Scene QA (scene_qa.h) from the colour image: a scene drawn from its seed, its facts, and
// questions with templates rotating from a seed of their own.
class NavQaSource : public QaSource {
 public:
  explicit NavQaSource(NavConfig config) : env_(config) {}
  QaScene scene(std::uint64_t scene_seed, int questions, bool held_out) override {
    sample_qa_scene(env_, scene_seed);
    const SceneFacts facts = scene_facts(env_);
    const auto pairs =
        sample_questions(facts, questions, mix_seed(scene_seed, 0x717565),  // "que"
                         held_out ? InstructionSplit::kHeldOut : InstructionSplit::kTrain);
    QaScene out;
    out.image = env_.observe().images.at("front");
    for (const auto& p : pairs) out.rows.emplace_back(p.question, p.answer);
    return out;
  }

 private:
  NavEnv env_;
};

class NavRecording : public Recording {
 public:
  nlohmann::json env_kwargs(const EnvOptions& options) const override {
    const NavConfig c = nav_config(options);
    return {{"image_width", c.image_width},
            {"image_height", c.image_height},
            {"physics_hz", c.physics_hz},
            {"control_hz", c.control_hz},
            {"stop_radius_m", c.stop_radius_m}};
  }
  ActionInterface default_interface(const World&) const override {
    return ActionInterface::kJsonCommand;
  }
  std::vector<std::string> extra_cameras() const override { return {"front_depth"}; }
  bool stores_camera(const std::string& camera) const override { return camera == "front"; }

  // The expert's command at full precision: its text prints distances and angles to two
  // places, so the numbers come from the expert itself when the text is its command.
  ActionLabel label(const Env& env, ActionInterface interface,
                    const Action& action) const override {
    if (interface != ActionInterface::kJsonCommand) return Recording::label(env, interface, action);
    JsonCommand command = json_expert(as_nav(env));
    if (command.to_json_text() != action.text) {
      const JsonCommandParse parsed = parse_json_command(action.text, JsonCommandLimits{});
      if (!parsed.command) {
        throw_invalid_argument("nav recording: the action '" + action.text +
                               "' is not a command: " + parsed.reason);
      }
      command = *parsed.command;
    }
    return {{command.kind == JsonCommand::Kind::kRotate ? 1.0 : 0.0, command.distance_m,
             command.signed_angle_rad()},
            action.text,
            {}};
  }

  std::vector<std::uint16_t> depth_mm(const Env& env) const override {
    const auto& depth = as_nav(env).last_depth().metres;
    std::vector<std::uint16_t> mm(depth.size());
    for (std::size_t i = 0; i < depth.size(); ++i) {
      mm[i] = static_cast<std::uint16_t>(std::clamp(std::lround(depth[i] * 1000.0), 0L, 65535L));
    }
    return mm;
  }

  std::unique_ptr<FrameSet> frame_set(const FrameSetOptions& options) const override {
    return make_frame_set(options);
  }
  nlohmann::json qa_settings(const EnvOptions& options) const override {
    const NavConfig c = nav_config(options);
    c.validate();
    return {{"image_width", c.image_width},
            {"image_height", c.image_height},
            {"fovy_deg", c.fovy_deg},
            {"centre_band", c.centre_band}};
  }
  std::unique_ptr<QaSource> qa_source(const EnvOptions& options) const override {
    NavConfig c = nav_config(options);
    c.render_depth = false;  // QA rows use the colour image only
    return std::make_unique<NavQaSource>(c);
  }
};

}  // namespace

const Recording& nav_recording() {
  static const NavRecording recording;
  return recording;
}

}  // namespace vla::sim::nav
