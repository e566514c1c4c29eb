#include "vla/sim/worlds/tabletop/tabletop_recording.h"

#include "vla/core/error.h"
#include "vla/sim/worlds/tabletop/tabletop_env.h"
#include "vla/sim/worlds/tabletop/tabletop_options.h"
#include "vla/sim/worlds/tabletop/tabletop_scene_qa.h"
#include "vla/sim/worlds/tabletop/tabletop_task_source.h"

namespace vla::sim::tabletop {
namespace {

class TabletopRecording : public Recording {
 public:
  nlohmann::json env_kwargs(const EnvOptions& options) const override {
    const TabletopConfig c = tabletop_config(options);
    return {{"image_width", c.image_width},   {"image_height", c.image_height},
            {"wrist_camera", c.wrist_camera}, {"physics_hz", c.physics_hz},
            {"control_hz", c.control_hz},     {"bell_episode_s", c.bell_episode_s}};
  }
  std::string task_list_key() const override { return "families"; }
  std::vector<std::string> extra_action_spaces() const override {
    return {"joint_delta", "ee_delta"};
  }
  bool stores_timestamps() const override { return true; }

  // The other two spaces are derived from the joint-position target, so an episode stores
  // the same motion three ways.
  ActionLabel label(const Env& env, ActionInterface interface,
                    const Action& action) const override {
    if (interface != ActionInterface::kJointPosition) {
      throw_invalid_argument(
          "tabletop recording: episodes are recorded in joint_position (the "
          "delta spaces are stored beside it), not " +
          to_string(interface));
    }
    if (action.values.size() != kArmJoints + 1) {
      throw Error(ErrorCategory::kInternal, "tabletop recording: a joint_position action has " +
                                                std::to_string(kArmJoints + 1) + " values, got " +
                                                std::to_string(action.values.size()));
    }
    const TabletopEnv& t = as_tabletop(env);
    JointVector target{};
    for (int i = 0; i < kArmJoints; ++i) target[i] = action.values[i];
    const double gripper = action.values[kArmJoints];
    return {action.values,
            "",
            {t.joint_delta_action(target, gripper), t.ee_delta_action(target, gripper)}};
  }
  std::string annotations(const Env& env, std::uint64_t seed) const override {
    const TabletopEnv& t = as_tabletop(env);
    return annotation_json(t.scene(), t.tabletop_task(), seed).dump();
  }
  AudioClip episode_audio(const Env& env) const override {
    return as_tabletop(env).episode_audio();
  }
  // Scene QA (tabletop_scene_qa.h): rows depend on the scene and the front image's size only.
  nlohmann::json qa_settings(const EnvOptions& options) const override {
    const TabletopConfig c = tabletop_config(options);
    c.validate();
    return {{"image_width", c.image_width}, {"image_height", c.image_height}, {"camera", "front"}};
  }
  std::unique_ptr<QaSource> qa_source(const EnvOptions& options) const override {
    TabletopConfig c = tabletop_config(options);
    c.wrist_camera = false;  // QA rows use the front image only
    return make_scene_qa_source(c);
  }
};

}  // namespace

const Recording& tabletop_recording() {
  static const TabletopRecording recording;
  return recording;
}

}  // namespace vla::sim::tabletop
