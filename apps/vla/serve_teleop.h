// `vla serve --teleop`: the browser drives the robot (web/teleop.html) through a
// runtime::TeleopSource in place of a policy, and a runtime::SessionRecorder records what it does
// into an episode dataset (docs/teleop.md). The pieces serve.cpp wires in.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vla/runtime/runtime_config.h"
#include "vla/runtime/session.h"
#include "vla/runtime/teleop_source.h"

namespace vla::app {

// Where recordings go without --episode-log.
inline constexpr const char* kDefaultRecordingDir = "recordings";

// The runtime settings an operator needs, ahead of the user's --set overrides (which win): the
// newest chunk only (no ensembling lag behind the keys), fresh chunks every 40 ms, a 10-minute
// step budget.
std::vector<std::string> teleop_overrides(const std::vector<std::string>& user);

std::shared_ptr<runtime::TeleopSource> make_teleop_source(const runtime::RuntimeConfig& config);

// Creates the recorder over `dir` (kDefaultRecordingDir when empty), feeds it the session's
// ticks and hands it to `source` for the endpoints; returns the directory.
std::string attach_teleop_recorder(runtime::Session& session, runtime::TeleopSource& source,
                                   const runtime::RuntimeConfig& config, const std::string& dir);

}  // namespace vla::app
