// Scene questions for the `nav` world: what the front camera shows, read from privileged
// geometry (SceneFacts), turned into short canonical (question, answer) pairs for VLM
// pretraining (captioning + visual question answering), and a sampler of robot poses that
// gives scenes with targets visible, partly visible (cut by the image border) and absent.
//
// Contract:
//  * Facts come from NavEnv::view() (projection + ray-cast occlusion), so "visible" means what
//    the camera shows, and the side uses the env's centre band exactly as NavEnv::category()
//    does: a target the JSON labels call rotate_left is "left" here.
//  * Answers are short, lower-case, canonical strings, so exact match is a meaningful accuracy:
//    "yes" / "no", "left" / "centre" / "right", "about 1.5 metres", "2", "not visible",
//    "on the left, about 2 metres away", "a soccer ball on the left about 2 metres away and a
//    trash bin ahead about 1 metre away".
//  * Distances are rounded to the nearest 0.5 m, never below 0.5 m.
//  * Each template has four question paraphrases; as for instructions (instructions.h) every
//    fourth one (index 3) is held out, and training-split sampling never returns it.
//  * The same facts, seed and split give the same questions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vla/sim/worlds/nav/instructions.h"
#include "vla/sim/worlds/nav/nav_env.h"

namespace vla::sim::nav {

// Horizontal part of the image a visible target is in (the env's centre band splits it).
enum class ImageSide { kLeft, kCentre, kRight };
std::string to_string(ImageSide side);  // "left", "centre", "right"

struct TargetFacts {
  std::string name;      // "ball", "medkit", "trash_bin"
  std::string display;   // "soccer ball", "medical kit", "trash bin"
  std::string colour;    // as a person would name the model's materials, e.g. "white and red"
  bool present = false;  // in the room this episode
  bool visible = false;  // in the image and not fully occluded
  ImageSide side = ImageSide::kCentre;  // meaningful when visible
  double u = 0.0;                       // projected centre, 0 = left edge, 1 = right edge
  double distance_m = 0.0;              // camera to the target's surface, horizontal
  double rounded_distance_m = 0.0;      // nearest 0.5 m, at least 0.5 m
};

struct SceneFacts {
  std::string room;                  // ward room name; rooms look alike, so no question uses it
  std::vector<TargetFacts> targets;  // in target_specs() order
  int visible_count() const;
  // Throws vla::Error (invalid argument) for an unknown name.
  const TargetFacts& target(const std::string& name) const;
  // Visible targets ordered left to right in the image.
  std::vector<const TargetFacts*> visible_left_to_right() const;
};

// Facts at the env's current state (no rendering needed; works with NavConfig::render false).
SceneFacts scene_facts(const NavEnv& env);

// Nearest 0.5 m, at least 0.5 m.
double round_distance(double distance_m);

enum class QaTemplate {
  kCaption,      // "Describe what you see."
  kWhereIs,      // "Where is the soccer ball?"      → "on the left, about 2 metres away"
  kIsThere,      // "Is there a soccer ball?"        → "yes" / "no"
  kHowFar,       // "How far away is the soccer ball?" → "about 2 metres"
  kWhichSide,    // "Which side is the soccer ball on?" → "left" / "centre" / "right"
  kWhatIsThere,  // "What is on the left?"           → "a soccer ball and a trash bin" / "nothing"
  kCount,        // "How many target objects can you see?" → "0" … "3"
  kColour,       // "What colour is the soccer ball?" → "black and white" (asked when visible)
};
inline constexpr int kNumQaTemplates = 8;
std::string to_string(QaTemplate kind);  // "caption", "where_is", …

struct QaPair {
  QaTemplate kind = QaTemplate::kCaption;
  std::string subject;  // target name, side name ("left"…), or empty (caption, count)
  std::size_t paraphrase = 0;
  bool held_out = false;  // the paraphrase belongs to the held-out split
  std::string question;
  std::string answer;
};

// The paraphrases of one template, with "{object}" (display name) or "{where}" ("on the left",
// "in the centre", "on the right") placeholders, in the given split, in list order.
std::vector<std::string> question_paraphrases(QaTemplate kind,
                                              InstructionSplit split = InstructionSplit::kAll);

// One question about `subject` (target name for the per-target templates, side name for
// kWhatIsThere, ignored otherwise) with paraphrase `paraphrase` (index into the kAll list).
// Throws vla::Error (invalid argument) for a bad subject or paraphrase index.
QaPair make_question(const SceneFacts& facts, QaTemplate kind, const std::string& subject,
                     std::size_t paraphrase);

// The canonical answer alone (what make_question puts in QaPair::answer).
std::string answer(const SceneFacts& facts, QaTemplate kind, const std::string& subject);

// `count` questions about one scene, templates rotating from a seeded start so a dataset sees
// every template equally often; subjects chosen so yes/no and visible/not-visible answers
// stay balanced; no two identical questions unless the scene runs out of distinct ones.
std::vector<QaPair> sample_questions(const SceneFacts& facts, int count, std::uint64_t seed,
                                     InstructionSplit split = InstructionSplit::kTrain);

// How the robot was posed for a QA scene.
enum class QaPose {
  kStart,    // the episode's random start pose (natural views)
  kCentred,  // a present target near the image centre
  kSide,     // a present target clearly left or right of the centre band
  kEdge,     // a present target cut by the image border (partly visible)
  kAway,     // the camera turned away from a present target
};
std::string to_string(QaPose pose);

// Resets `env` with a scene drawn from `seed` (room, objects, goal target) and poses the robot:
// kStart, kCentred, kSide, kEdge, kAway equally often (kAway preferably with another target in
// view), retrying until place_robot succeeds and no present target is ambiguous (centre
// outside the image while part of it is inside). Returns the pose kind used; the robot may
// have been teleported since the reset, so call env.observe() for the image. Deterministic for
// a seed and env config. Throws vla::Error (internal) if no pose works in 200 attempts.
QaPose sample_qa_scene(NavEnv& env, std::uint64_t seed);

}  // namespace vla::sim::nav
