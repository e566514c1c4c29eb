#include "vla/sim/worlds/tabletop/tabletop_reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "vla/core/error.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"

namespace vla::sim::tabletop {
namespace {

const std::array<const char*, 8> kCategories = {kCube, kCylinder, kTape,   kSponge,
                                                kBin,  kBowl,     "block", "object"};

void check_category(const std::string& category) {
  if (std::find(kCategories.begin(), kCategories.end(), category) == kCategories.end()) {
    throw_invalid_argument("tabletop reference: unknown category '" + category +
                           "'; expected cube, cylinder, tape, sponge, bin, bowl, block or object");
  }
}

double horizontal_distance(const TabletopObject& a, const TabletopObject& b) {
  return std::hypot(a.position[0] - b.position[0], a.position[1] - b.position[1]);
}

// Signed amount by which `o` satisfies a spatial relation to `anchor` (> 0: it holds).
double relation_offset(Relation r, const TabletopObject& o, const TabletopObject& anchor) {
  switch (r) {
    case Relation::kLeftOf:
      return o.position[1] - anchor.position[1];
    case Relation::kRightOf:
      return anchor.position[1] - o.position[1];
    case Relation::kInFrontOf:
      return anchor.position[0] - o.position[0];
    case Relation::kBehind:
      return o.position[0] - anchor.position[0];
    default:
      return 0.0;
  }
}

bool directional(Relation r) {
  return r == Relation::kLeftOf || r == Relation::kRightOf || r == Relation::kInFrontOf ||
         r == Relation::kBehind;
}

// Objects matching the words before any relation or superlative.
std::vector<int> base_candidates(const TabletopScene& scene, const Reference& ref) {
  check_category(ref.category);
  std::vector<int> out;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const TabletopObject& o = scene.objects[i];
    if (!in_category(o, ref.category)) continue;
    if (!ref.colour.empty() && o.color != ref.colour) continue;
    if (!ref.not_colour.empty() && o.color == ref.not_colour) continue;
    out.push_back(static_cast<int>(i));
  }
  return out;
}

int unique_anchor(const TabletopScene& scene, const Reference& ref) {
  Reference a;
  a.category = ref.anchor_category;
  a.colour = ref.anchor_colour;
  const std::vector<int> found = base_candidates(scene, a);
  return found.size() == 1 ? found[0] : -1;
}

// Keeps the candidates with the extreme value of `key` (all ties).
template <typename Key>
std::vector<int> keep_extreme(const std::vector<int>& in, bool largest, Key key) {
  if (in.empty()) return in;
  double best =
      largest ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  for (int i : in) best = largest ? std::max(best, key(i)) : std::min(best, key(i));
  std::vector<int> out;
  for (int i : in) {
    if (key(i) == best) out.push_back(i);
  }
  return out;
}

// The runner-up value of `key` among `in` without `winner` (nullopt if there is none).
template <typename Key>
std::optional<double> runner_up(const std::vector<int>& in, int winner, bool largest, Key key) {
  std::optional<double> best;
  for (int i : in) {
    if (i == winner) continue;
    const double v = key(i);
    if (!best || (largest ? v > *best : v < *best)) best = v;
  }
  return best;
}

// Candidates after the relation filter (before the superlative), -2 anchor marker if the anchor
// is not unique.
std::vector<int> after_relation(const TabletopScene& scene, const Reference& ref,
                                const std::vector<int>& base, int anchor) {
  if (ref.relation == Relation::kNone) return base;
  std::vector<int> others;
  for (int i : base) {
    if (i != anchor) others.push_back(i);
  }
  const TabletopObject& a = scene.objects[static_cast<std::size_t>(anchor)];
  if (directional(ref.relation)) {
    std::vector<int> out;
    for (int i : others) {
      if (relation_offset(ref.relation, scene.objects[static_cast<std::size_t>(i)], a) > 0.0) {
        out.push_back(i);
      }
    }
    return out;
  }
  return keep_extreme(others, ref.relation == Relation::kFarthestFrom, [&](int i) {
    return horizontal_distance(scene.objects[static_cast<std::size_t>(i)], a);
  });
}

std::string pick(const std::vector<std::string>& words, int style) {
  return words[static_cast<std::size_t>(style) % words.size()];
}

}  // namespace

Workspace arm_workspace() {
  // The bounding box of the annular sector r0..r1, |bearing| <= max_bearing (< 90°).
  const ReachRegion& reach = reach_region();
  Workspace w;
  w.x_min = reach.r0 * std::cos(reach.max_bearing);
  w.x_max = reach.r1;
  w.y_max = reach.r1 * std::sin(reach.max_bearing);
  w.y_min = -w.y_max;
  return w;
}

Reference make_reference(const std::string& category, const std::string& colour) {
  Reference r;
  r.category = category;
  r.colour = colour;
  return r;
}

ReferenceForm Reference::form() const {
  if (relation != Relation::kNone) return ReferenceForm::kRelational;
  if (!not_colour.empty()) return ReferenceForm::kNegation;
  if (superlative != Superlative::kNone) return ReferenceForm::kSuperlative;
  if (!colour.empty()) {
    return category == "object" ? ReferenceForm::kColourOnly : ReferenceForm::kColourKind;
  }
  return ReferenceForm::kKind;
}

bool in_category(const TabletopObject& object, const std::string& category) {
  if (category == "object") return object.graspable();
  if (category == "block") return object.kind == kCube || object.kind == kCylinder;
  return object.kind == category;
}

bool is_container(const TabletopObject& object) {
  return object.kind == kBin || object.kind == kBowl;
}

double bigness(const TabletopObject& object) {
  return object.size_m * object.size_m * object.height_m;
}

bool is_inside(const TabletopObject& object, const TabletopObject& container) {
  return is_container(container) && &object != &container &&
         horizontal_distance(object, container) < container.size_m / 2.0;
}

int container_of(const TabletopScene& scene, int index) {
  const TabletopObject& o = scene.objects.at(static_cast<std::size_t>(index));
  if (is_container(o)) return -1;
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    if (static_cast<int>(j) != index && is_inside(o, scene.objects[j])) return static_cast<int>(j);
  }
  return -1;
}

std::vector<int> resolve(const TabletopScene& scene, const Reference& ref) {
  const std::vector<int> base = base_candidates(scene, ref);
  int anchor = -1;
  if (ref.relation != Relation::kNone) {
    check_category(ref.anchor_category);
    anchor = unique_anchor(scene, ref);
    if (anchor < 0) return {};
  }
  const std::vector<int> related = after_relation(scene, ref, base, anchor);
  if (ref.superlative == Superlative::kNone) return related;
  return keep_extreme(related, ref.superlative == Superlative::kBiggest,
                      [&](int i) { return bigness(scene.objects[static_cast<std::size_t>(i)]); });
}

bool is_clear(const TabletopScene& scene, const Reference& ref, int index) {
  const std::vector<int> found = resolve(scene, ref);
  if (found.size() != 1 || found[0] != index) return false;
  const std::vector<int> base = base_candidates(scene, ref);
  std::vector<int> pool = base;
  if (ref.relation != Relation::kNone) {
    const int anchor = unique_anchor(scene, ref);
    const TabletopObject& a = scene.objects[static_cast<std::size_t>(anchor)];
    std::erase(pool, anchor);
    if (directional(ref.relation)) {
      // No candidate may sit in the band where a person could argue either way.
      for (int i : pool) {
        const double off =
            relation_offset(ref.relation, scene.objects[static_cast<std::size_t>(i)], a);
        if (std::abs(off) < kRelationMargin) return false;
      }
    } else {
      const bool far = ref.relation == Relation::kFarthestFrom;
      auto dist = [&](int i) {
        return horizontal_distance(scene.objects[static_cast<std::size_t>(i)], a);
      };
      const auto second = runner_up(pool, index, far, dist);
      if (second && std::abs(*second - dist(index)) < kDistanceGap) return false;
    }
    pool = after_relation(scene, ref, base, anchor);
  }
  if (ref.superlative != Superlative::kNone) {
    const bool big = ref.superlative == Superlative::kBiggest;
    auto size = [&](int i) { return bigness(scene.objects[static_cast<std::size_t>(i)]); };
    const auto second = runner_up(pool, index, big, size);
    if (second) {
      const double hi = big ? size(index) : *second, lo = big ? *second : size(index);
      if (hi < kBignessRatio * lo) return false;
    }
  }
  return true;
}

std::string noun(const std::string& category, int style) {
  if (category == kTape) return pick({"tape", "roll of tape", "tape roll"}, style);
  if (category == "object") return pick({"object", "item", "thing"}, style);
  if (category == kBin) return pick({"bin", "bin", "container bin"}, style);
  return category;
}

std::string plural(const std::string& category) {
  if (category == kTape) return "tape rolls";
  return category + "s";
}

std::string indefinite(const TabletopObject& object) {
  const std::string n = object.kind == kTape ? "tape roll" : object.kind;
  const std::string words = object.color.empty() ? n : object.color + " " + n;
  const bool vowel = std::string("aeiou").find(words[0]) != std::string::npos;
  return (vowel ? "an " : "a ") + words;
}

std::string describe(const Reference& ref, int style) {
  std::string out = "the";
  if (ref.superlative == Superlative::kBiggest) out += " " + pick({"biggest", "largest"}, style);
  if (ref.superlative == Superlative::kSmallest) out += " " + pick({"smallest", "tiniest"}, style);
  if (!ref.colour.empty()) out += " " + ref.colour;
  out += " " + noun(ref.category, style);
  if (!ref.not_colour.empty()) {
    out += " " + pick({"that is not ", "that isn't ", "which is not "}, style) + ref.not_colour;
  }
  if (ref.relation != Relation::kNone) {
    std::string rel;
    switch (ref.relation) {
      case Relation::kLeftOf:
        rel = pick({"left of", "to the left of", "on the left of"}, style);
        break;
      case Relation::kRightOf:
        rel = pick({"right of", "to the right of", "on the right of"}, style);
        break;
      case Relation::kInFrontOf:
        rel = pick({"in front of", "closer to you than"}, style);
        break;
      case Relation::kBehind:
        rel = pick({"behind", "farther from you than", "behind"}, style);
        break;
      case Relation::kClosestTo:
        rel = pick({"closest to", "nearest to", "nearest"}, style);
        break;
      case Relation::kFarthestFrom:
        rel = pick({"farthest from", "furthest from"}, style);
        break;
      case Relation::kNone:
        break;
    }
    out += " " + rel + " the";
    if (!ref.anchor_colour.empty()) out += " " + ref.anchor_colour;
    out += " " + noun(ref.anchor_category, 0);
  }
  return out;
}

std::vector<Reference> unique_references(const TabletopScene& scene, int index) {
  const TabletopObject& o = scene.objects.at(static_cast<std::size_t>(index));
  std::vector<Reference> out;
  auto add = [&](const Reference& r) {
    if (is_clear(scene, r, index) && std::find(out.begin(), out.end(), r) == out.end()) {
      out.push_back(r);
    }
  };
  std::vector<std::string> cats = {o.kind};
  if (in_category(o, "block")) cats.push_back("block");
  if (o.graspable()) cats.push_back("object");
  auto count = [&](const Reference& r) { return base_candidates(scene, r).size(); };

  for (const std::string& c : cats) {
    if (c != "object") add(make_reference(c));
    add(make_reference(c, o.color));
  }
  // Superlatives and negations only where the category holds a choice.
  for (const std::string& c : cats) {
    for (const std::string& colour : {std::string(), o.color}) {
      Reference r = make_reference(c, colour);
      if (count(r) < 2) continue;
      for (Superlative s : {Superlative::kBiggest, Superlative::kSmallest}) {
        r.superlative = s;
        add(r);
      }
    }
    const Reference all = make_reference(c);
    if (count(all) < 2) continue;
    for (int j : base_candidates(scene, all)) {
      const std::string& other = scene.objects[static_cast<std::size_t>(j)].color;
      if (other == o.color) continue;
      Reference r = make_reference(c);
      r.not_colour = other;
      add(r);
    }
  }
  // Relations to every other object that its kind or colour + kind names.
  if (o.graspable()) {
    for (std::size_t j = 0; j < scene.objects.size(); ++j) {
      if (static_cast<int>(j) == index) continue;
      const TabletopObject& a = scene.objects[j];
      Reference anchor = make_reference(a.kind);
      if (count(anchor) != 1) anchor.colour = a.color;
      if (count(anchor) != 1) continue;
      for (const std::string& c : {o.kind, std::string("object")}) {
        for (Relation rel : {Relation::kLeftOf, Relation::kRightOf, Relation::kInFrontOf,
                             Relation::kBehind, Relation::kClosestTo, Relation::kFarthestFrom}) {
          Reference r = make_reference(c);
          r.relation = rel;
          r.anchor_category = a.kind;
          r.anchor_colour = anchor.colour;
          add(r);
        }
      }
    }
  }
  return out;
}

std::optional<Reference> simplest_reference(const TabletopScene& scene, int index) {
  const std::vector<Reference> all = unique_references(scene, index);
  for (ReferenceForm f :
       {ReferenceForm::kKind, ReferenceForm::kColourKind, ReferenceForm::kColourOnly,
        ReferenceForm::kSuperlative, ReferenceForm::kNegation, ReferenceForm::kRelational}) {
    for (const Reference& r : all) {
      // "block" is a looser noun than the kind; prefer the kind's own word.
      if (r.form() == f && r.category != "block") return r;
    }
    for (const Reference& r : all) {
      if (r.form() == f) return r;
    }
  }
  return std::nullopt;
}

}  // namespace vla::sim::tabletop
