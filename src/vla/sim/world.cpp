#include "vla/sim/world.h"

#include <algorithm>

#include "vla/core/error.h"
#include "vla/sim/rl_task.h"

namespace vla::sim {

bool Features::takes(ActionInterface interface) const {
  return std::any_of(actions.begin(), actions.end(),
                     [&](const ActionSpace& a) { return a.interface == interface; });
}

const ActionSpace& Features::action(ActionInterface interface) const {
  for (const auto& a : actions) {
    if (a.interface == interface) return a;
  }
  std::string known;
  for (const auto& a : actions) known += (known.empty() ? "" : ", ") + to_string(a.interface);
  throw_invalid_argument("this world takes no " + to_string(interface) +
                         " actions; it takes: " + known);
}

void World::check_target(const std::string& target) const {
  const std::vector<std::string> known = targets();
  if (std::find(known.begin(), known.end(), target) != known.end()) return;
  std::string names;
  for (const auto& t : known) names += (names.empty() ? "" : ", ") + t;
  throw_invalid_argument("unknown " + name() + " target '" + target + "'; known: " + names);
}

BenchmarkSuite World::suite(const std::string& suite_name, const SuiteRequest&) const {
  std::string known;
  for (const auto& s : suites()) known += (known.empty() ? "" : ", ") + s;
  throw_invalid_argument("the " + name() + " world has no benchmark suite '" + suite_name +
                         "' (it has: " + (known.empty() ? "none" : known) + ")");
}

std::unique_ptr<RlTask> World::make_rl_task(const std::string& task_name, const RlOptions&) const {
  std::string known;
  for (const auto& t : rl_tasks()) known += (known.empty() ? "" : ", ") + t;
  throw_invalid_argument("the " + name() + " world has no reinforcement-learning task '" +
                         task_name + "' (it has: " + (known.empty() ? "none" : known) + ")");
}

void World::check_optional_cameras(const std::vector<std::string>& cameras) const {
  const auto& all = features().cameras;
  for (const auto& camera : cameras) {
    const bool ok = std::any_of(all.begin(), all.end(), [&](const CameraFeature& c) {
      return c.optional && c.name == camera;
    });
    if (ok) continue;
    std::string known;
    for (const auto& c : all) {
      if (c.optional) known += (known.empty() ? "" : ", ") + c.name;
    }
    throw_invalid_argument("'" + camera + "' is not an optional camera of the " + name() +
                           " world (it has: " + (known.empty() ? "none" : known) + ")");
  }
}

std::vector<CameraFeature> World::rendered_cameras(
    const std::vector<std::string>& extra_cameras) const {
  std::vector<CameraFeature> out;
  for (const CameraFeature& c : features().cameras) {
    const bool asked =
        std::find(extra_cameras.begin(), extra_cameras.end(), c.name) != extra_cameras.end();
    if (!c.optional || asked) out.push_back(c);
  }
  return out;
}

}  // namespace vla::sim
