#include "vla/sim/worlds/nav/scene_qa.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/nav/nav_env.h"

namespace vla::sim::nav {
namespace {

constexpr double kIsThereVisibleOdds = 0.65;

// Named after the materials in nav_model.cpp (ball_white/black, medkit_white/red, bin); the
// per-episode jitter is a few percent, so the names hold in every episode.
std::string colour_of(const std::string& target) {
  if (target == "ball") return "black and white";
  if (target == "medkit") return "white and red";
  if (target == "trash_bin") return "green";
  return "unknown";
}

const std::array<ImageSide, 3> kSides = {ImageSide::kLeft, ImageSide::kCentre, ImageSide::kRight};

ImageSide parse_side(const std::string& name) {
  for (ImageSide s : kSides) {
    if (to_string(s) == name) return s;
  }
  throw_invalid_argument("scene QA: unknown image side '" + name +
                         "'; expected left, centre or right");
}

// "on the left" / "in the centre" / "on the right": the {where} of kWhatIsThere questions.
std::string where_phrase(ImageSide side) {
  return side == ImageSide::kCentre ? "in the centre" : "on the " + to_string(side);
}

// How a side reads inside an answer: the seed's "ahead" for the centre.
std::string side_phrase(ImageSide side) {
  return side == ImageSide::kCentre ? "ahead" : "on the " + to_string(side);
}

std::string metres(double rounded) {
  char number[16];
  if (std::abs(rounded - std::round(rounded)) < 1e-9) {
    std::snprintf(number, sizeof number, "%d", static_cast<int>(std::lround(rounded)));
  } else {
    std::snprintf(number, sizeof number, "%.1f", rounded);
  }
  return std::string(number) + (std::abs(rounded - 1.0) < 1e-9 ? " metre" : " metres");
}

std::string join_and(const std::vector<std::string>& parts) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += i + 1 == parts.size() ? " and " : ", ";
    out += parts[i];
  }
  return out;
}

std::string replace_all(std::string text, const std::string& key, const std::string& value) {
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at)) {
    text.replace(at, key.size(), value);
    at += value.size();
  }
  return text;
}

bool per_target(QaTemplate kind) {
  return kind == QaTemplate::kWhereIs || kind == QaTemplate::kIsThere ||
         kind == QaTemplate::kHowFar || kind == QaTemplate::kWhichSide ||
         kind == QaTemplate::kColour;
}

// Four per template; index 3 is held out (see the header).
const std::vector<std::string>& all_paraphrases(QaTemplate kind) {
  static const std::array<std::vector<std::string>, kNumQaTemplates> lists = {{
      {"Describe what you see.", "What is in front of the robot?",
       "Describe the scene in front of you.", "What can you see in this image?"},
      {"Where is the {object}?", "Where is the {object} in the image?",
       "Tell me where the {object} is.", "In which direction is the {object}?"},
      {"Is there a {object}?", "Can you see a {object}?", "Is a {object} visible?",
       "Do you see a {object} in the picture?"},
      {"How far away is the {object}?", "How far is the {object}?",
       "What is the distance to the {object}?", "How many metres away is the {object}?"},
      {"Which side is the {object} on?",
       "Is the {object} on the left, in the centre or on the right?",
       "In which part of the image is the {object}?",
       "On which side of the image is the {object}?"},
      {"What is {where}?", "Which objects are {where}?", "What do you see {where}?",
       "Name the objects {where}."},
      {"How many target objects can you see?",
       "How many of the soccer ball, medical kit and trash bin are visible?",
       "Count the target objects in view.", "How many target objects are in the image?"},
      {"What colour is the {object}?", "What colours does the {object} have?",
       "Which colour is the {object}?", "Describe the colour of the {object}."},
  }};
  return lists[static_cast<std::size_t>(kind)];
}

double half_fov_h(const NavConfig& c) {
  return std::atan(std::tan(c.fovy_deg * std::numbers::pi / 360.0) * c.image_width /
                   c.image_height);
}

// Angle subtended by half the target's footprint, seen from the camera.
double angular_radius(const PlacedObject& o, const TargetView& v) {
  const double r = o.circle ? o.half_x : std::hypot(o.half_x, o.half_y);
  return std::atan2(r, v.distance_m + r);
}

const PlacedObject* placed(const NavEnv& env, const std::string& name) {
  for (const auto& o : env.objects()) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

// A present target whose centre is outside the image while part of it may be inside: neither
// "visible" nor "not visible" would be a fair answer, so such scenes are not used.
bool any_ambiguous(const NavEnv& env) {
  const double half_fov = half_fov_h(env.config());
  for (const auto& spec : target_specs()) {
    const TargetView v = env.view(spec.name);
    if (!v.present || !v.in_front || v.in_image) continue;
    const PlacedObject* o = placed(env, spec.name);
    if (std::abs(v.bearing_rad) - angular_radius(*o, v) < half_fov) return true;
  }
  return false;
}

bool cut_by_border(const NavEnv& env, const PlacedObject& o, const TargetView& v) {
  return std::abs(v.bearing_rad) + angular_radius(o, v) > half_fov_h(env.config());
}

}  // namespace

std::string to_string(ImageSide side) {
  switch (side) {
    case ImageSide::kLeft:
      return "left";
    case ImageSide::kCentre:
      return "centre";
    case ImageSide::kRight:
      return "right";
  }
  return "?";
}

std::string to_string(QaTemplate kind) {
  switch (kind) {
    case QaTemplate::kCaption:
      return "caption";
    case QaTemplate::kWhereIs:
      return "where_is";
    case QaTemplate::kIsThere:
      return "is_there";
    case QaTemplate::kHowFar:
      return "how_far";
    case QaTemplate::kWhichSide:
      return "which_side";
    case QaTemplate::kWhatIsThere:
      return "what_is_there";
    case QaTemplate::kCount:
      return "count";
    case QaTemplate::kColour:
      return "colour";
  }
  return "?";
}

std::string to_string(QaPose pose) {
  switch (pose) {
    case QaPose::kStart:
      return "start";
    case QaPose::kCentred:
      return "centred";
    case QaPose::kSide:
      return "side";
    case QaPose::kEdge:
      return "edge";
    case QaPose::kAway:
      return "away";
  }
  return "?";
}

double round_distance(double distance_m) {
  return std::max(0.5, std::round(distance_m * 2.0) / 2.0);
}

int SceneFacts::visible_count() const {
  return static_cast<int>(
      std::count_if(targets.begin(), targets.end(), [](const auto& t) { return t.visible; }));
}

const TargetFacts& SceneFacts::target(const std::string& name) const {
  for (const auto& t : targets) {
    if (t.name == name) return t;
  }
  throw_invalid_argument("scene QA: unknown target '" + name + "'; known: ball, medkit, trash_bin");
}

std::vector<const TargetFacts*> SceneFacts::visible_left_to_right() const {
  std::vector<const TargetFacts*> out;
  for (const auto& t : targets) {
    if (t.visible) out.push_back(&t);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const auto* a, const auto* b) { return a->u < b->u; });
  return out;
}

SceneFacts scene_facts(const NavEnv& env) {
  SceneFacts facts;
  facts.room = env.room().name;
  const double band = env.config().centre_band;
  for (const TargetSpec& spec : target_specs()) {
    const TargetView v = env.view(spec.name);
    TargetFacts t;
    t.name = spec.name;
    t.display = spec.display;
    t.colour = colour_of(spec.name);
    t.present = v.present;
    t.visible = v.visible;
    t.u = v.u;
    // The same thresholds as NavEnv::category(), so "left" here is rotate_left there.
    t.side = v.u < 0.5 - band / 2   ? ImageSide::kLeft
             : v.u > 0.5 + band / 2 ? ImageSide::kRight
                                    : ImageSide::kCentre;
    t.distance_m = v.distance_m;
    t.rounded_distance_m = round_distance(v.distance_m);
    facts.targets.push_back(std::move(t));
  }
  return facts;
}

std::vector<std::string> question_paraphrases(QaTemplate kind, InstructionSplit split) {
  const auto& all = all_paraphrases(kind);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const bool held_out = is_held_out_index(i);
    if (split == InstructionSplit::kAll || held_out == (split == InstructionSplit::kHeldOut)) {
      out.push_back(all[i]);
    }
  }
  return out;
}

std::string answer(const SceneFacts& facts, QaTemplate kind, const std::string& subject) {
  switch (kind) {
    case QaTemplate::kCaption: {
      std::vector<std::string> parts;
      for (const TargetFacts* t : facts.visible_left_to_right()) {
        parts.push_back("a " + t->display + " " + side_phrase(t->side) + " about " +
                        metres(t->rounded_distance_m) + " away");
      }
      return parts.empty() ? "no target objects in view" : join_and(parts);
    }
    case QaTemplate::kWhatIsThere: {
      const ImageSide side = parse_side(subject);
      std::vector<std::string> parts;
      for (const TargetFacts* t : facts.visible_left_to_right()) {
        if (t->side == side) parts.push_back("a " + t->display);
      }
      return parts.empty() ? "nothing" : join_and(parts);
    }
    case QaTemplate::kCount:
      return std::to_string(facts.visible_count());
    case QaTemplate::kWhereIs:
    case QaTemplate::kIsThere:
    case QaTemplate::kHowFar:
    case QaTemplate::kWhichSide:
    case QaTemplate::kColour:
      break;
  }
  const TargetFacts& t = facts.target(subject);
  if (kind == QaTemplate::kIsThere) return t.visible ? "yes" : "no";
  if (!t.visible) return "not visible";
  switch (kind) {
    case QaTemplate::kWhereIs:
      return side_phrase(t.side) + ", about " + metres(t.rounded_distance_m) + " away";
    case QaTemplate::kHowFar:
      return "about " + metres(t.rounded_distance_m);
    case QaTemplate::kWhichSide:
      return to_string(t.side);
    case QaTemplate::kColour:
      return t.colour;
    default:
      break;
  }
  throw Error(ErrorCategory::kInternal, "scene QA: unhandled template " + to_string(kind));
}

QaPair make_question(const SceneFacts& facts, QaTemplate kind, const std::string& subject,
                     std::size_t paraphrase) {
  const auto& all = all_paraphrases(kind);
  if (paraphrase >= all.size()) {
    throw_invalid_argument("scene QA: paraphrase index " + std::to_string(paraphrase) +
                           " out of range for template " + to_string(kind) + " (has " +
                           std::to_string(all.size()) + ")");
  }
  QaPair q;
  q.kind = kind;
  q.paraphrase = paraphrase;
  q.held_out = is_held_out_index(paraphrase);
  q.answer = answer(facts, kind, subject);  // validates the subject
  if (per_target(kind)) {
    q.subject = subject;
    q.question = replace_all(all[paraphrase], "{object}", facts.target(subject).display);
  } else if (kind == QaTemplate::kWhatIsThere) {
    q.subject = subject;
    q.question = replace_all(all[paraphrase], "{where}", where_phrase(parse_side(subject)));
  } else {
    q.question = all[paraphrase];
  }
  return q;
}

std::vector<QaPair> sample_questions(const SceneFacts& facts, int count, std::uint64_t seed,
                                     InstructionSplit split) {
  if (count < 0) throw_invalid_argument("sample_questions: count must be >= 0");
  Rng rng(seed);
  std::vector<std::size_t> paraphrases;
  for (std::size_t i = 0; i < all_paraphrases(QaTemplate::kCaption).size(); ++i) {
    const bool held_out = is_held_out_index(i);
    if (split == InstructionSplit::kAll || held_out == (split == InstructionSplit::kHeldOut)) {
      paraphrases.push_back(i);
    }
  }
  std::vector<std::string> visible, hidden;
  for (const auto& t : facts.targets) (t.visible ? visible : hidden).push_back(t.name);
  std::vector<std::string> occupied, empty;
  for (ImageSide side : kSides) {
    bool any = false;
    for (const auto& t : facts.targets) any = any || (t.visible && t.side == side);
    (any ? occupied : empty).push_back(to_string(side));
  }
  // Picks from `preferred` with probability p, else from the other list (falling back when
  // one is empty), so answers stay balanced even in scenes where one kind dominates.
  auto pick = [&](const std::vector<std::string>& preferred, const std::vector<std::string>& other,
                  double p) -> std::string {
    const bool first = rng.bernoulli(p);
    const auto& list = (first && !preferred.empty()) || other.empty() ? preferred : other;
    return list[static_cast<std::size_t>(
        rng.uniform_int(0, static_cast<std::int64_t>(list.size()) - 1))];
  };

  std::vector<QaPair> out;
  std::set<std::string> asked, questions;
  std::set<QaTemplate> kinds;
  const int start = static_cast<int>(rng.uniform_int(0, kNumQaTemplates - 1));
  for (int i = 0; i < count; ++i) {
    auto kind = static_cast<QaTemplate>((start + i) % kNumQaTemplates);
    // Colour is knowledge about what is in view; with nothing in view ask something this
    // scene has not had yet (never is-there, whose yes/no balance is tuned above).
    if (kind == QaTemplate::kColour && visible.empty()) {
      for (QaTemplate other : {QaTemplate::kWhatIsThere, QaTemplate::kCaption, QaTemplate::kCount,
                               QaTemplate::kWhereIs, QaTemplate::kHowFar, QaTemplate::kWhichSide}) {
        kind = other;
        if (!kinds.count(other)) break;
      }
    }
    kinds.insert(kind);
    std::string subject;
    for (int attempt = 0; attempt < 8; ++attempt) {
      switch (kind) {
        case QaTemplate::kIsThere:
          // Slightly favour "yes" where both exist: scenes with nothing in view can only
          // answer "no", and this brings the dataset to about half and half.
          subject = pick(visible, hidden, kIsThereVisibleOdds);
          break;
        case QaTemplate::kWhereIs:
        case QaTemplate::kHowFar:
        case QaTemplate::kWhichSide:
          subject = pick(visible, hidden, 0.85);  // mostly about something in view
          break;
        case QaTemplate::kColour:
          subject = pick(visible, visible, 1.0);
          break;
        case QaTemplate::kWhatIsThere:
          subject = pick(occupied, empty, 0.75);
          break;
        case QaTemplate::kCaption:
        case QaTemplate::kCount:
          break;
      }
      if (!asked.count(to_string(kind) + "/" + subject)) break;
    }
    asked.insert(to_string(kind) + "/" + subject);
    const auto first = static_cast<std::size_t>(
        rng.uniform_int(0, static_cast<std::int64_t>(paraphrases.size()) - 1));
    QaPair q = make_question(facts, kind, subject, paraphrases[first]);
    // Another paraphrase when this exact question was already asked about the image.
    for (std::size_t k = 1; k < paraphrases.size() && questions.count(q.question); ++k) {
      q = make_question(facts, kind, subject, paraphrases[(first + k) % paraphrases.size()]);
    }
    questions.insert(q.question);
    out.push_back(std::move(q));
  }
  return out;
}

QaPose sample_qa_scene(NavEnv& env, std::uint64_t seed) {
  const std::vector<std::string> names = {"ball", "medkit", "trash_bin"};
  const double half_fov = half_fov_h(env.config());
  Rng choice(mix_seed(seed, 0x7161));  // "qa": the pose kind is fixed before any retry
  const auto pose = static_cast<QaPose>(choice.uniform_int(0, 4));
  for (std::uint64_t scene = 0; scene < 10; ++scene) {
    Rng rng(mix_seed(seed, 1 + scene));
    TaskSpec task;
    task.target = names[static_cast<std::size_t>(rng.uniform_int(0, 2))];
    // One reset (it renders) serves many pose attempts.
    env.reset(mix_seed(seed, 100 + scene), task);
    if (pose == QaPose::kStart) {
      if (!any_ambiguous(env)) return pose;
      continue;
    }
    std::vector<const PlacedObject*> present;
    for (const auto& name : names) {
      const PlacedObject* o = placed(env, name);
      if (o != nullptr && o->present) present.push_back(o);
    }
    for (int attempt = 0; attempt < 20; ++attempt) {
      const PlacedObject& focus = *present[static_cast<std::size_t>(
          rng.uniform_int(0, static_cast<std::int64_t>(present.size()) - 1))];
      const double r = focus.circle ? focus.half_x : std::hypot(focus.half_x, focus.half_y);
      double distance = 0, bearing = 0;
      switch (pose) {
        case QaPose::kCentred:
          distance = rng.uniform(0.5, 4.5);
          bearing =
              rng.uniform(-0.5, 0.5) * std::atan(env.config().centre_band * std::tan(half_fov));
          break;
        case QaPose::kSide: {
          distance = rng.uniform(0.7, 4.0);
          const double band = std::atan(env.config().centre_band * std::tan(half_fov));
          bearing = rng.uniform(band + 0.03, half_fov - 0.05);
          break;
        }
        case QaPose::kEdge: {
          distance = rng.uniform(0.7, 3.5);
          const double alpha = std::atan2(r, distance + r);
          bearing = rng.uniform(half_fov - 0.9 * alpha, half_fov - 0.005);
          break;
        }
        case QaPose::kAway:
          distance = rng.uniform(0.5, 4.5);
          bearing = rng.uniform(half_fov + 0.15, std::numbers::pi);
          break;
        case QaPose::kStart:
          break;
      }
      if (rng.bernoulli(0.5)) bearing = -bearing;
      const double around = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const double reach = r + distance + kCameraAhead;
      const double x = focus.x + reach * std::cos(around), y = focus.y + reach * std::sin(around);
      const double yaw = std::atan2(focus.y - y, focus.x - x) - bearing;
      if (!env.place_robot(Pose2{x, y, wrap_angle(yaw)})) continue;
      // The camera decides: keep the pose only if it shows what the pose kind promises.
      const TargetView v = env.view(focus.name);
      const SceneFacts facts = scene_facts(env);
      const TargetFacts& f = facts.target(focus.name);
      bool ok = false;
      switch (pose) {
        case QaPose::kCentred:
          ok = f.visible && f.side == ImageSide::kCentre;
          break;
        case QaPose::kSide:
          ok = f.visible && f.side != ImageSide::kCentre && !cut_by_border(env, focus, v);
          break;
        case QaPose::kEdge:
          ok = f.visible && cut_by_border(env, focus, v);
          break;
        case QaPose::kAway:
          // Prefer another target in view: "is there X?" must be told from "is there
          // anything?"; start poses already give plenty of empty views.
          ok = !f.visible && (facts.visible_count() > 0 || present.size() == 1 || attempt >= 10);
          break;
        case QaPose::kStart:
          break;
      }
      if (ok && !any_ambiguous(env)) return pose;
    }
  }
  throw Error(ErrorCategory::kInternal, "sample_qa_scene: no '" + to_string(pose) +
                                            "' pose for seed " + std::to_string(seed) +
                                            " in 200 attempts");
}

}  // namespace vla::sim::nav
