// Referring expressions for the tabletop world: a small structured form of phrases such as
// "the red cube", "the biggest cylinder", "the block that is not blue", "the cube left of the
// bowl" or "the cylinder closest to the bin", a resolver that says which scene objects a phrase
// picks out, and a generator of every phrase that picks out one object clearly.
//
// Contract:
//  * Frame (tabletop_scene.h): the robot base is at the origin facing +x. Words take the robot's
//    point of view: "left of A" = larger y than A, "right of A" = smaller y, "in front of A" =
//    closer to the robot = smaller x, "behind A" = larger x. A camera that looks back at the
//    robot sees left and right mirrored.
//  * Categories: a kind ("cube", "cylinder", "tape", "sponge", "bin", "bowl"), "block" (cube or
//    cylinder) or "object" (any graspable object).
//  * resolve() applies, in order: category, colour, negated colour, relation to the anchor, then
//    the size superlative; it returns every object that fits (scene order). The anchor must be
//    unique by its own words, otherwise nothing resolves.
//  * is_clear() adds perceptual margins so a person looking at the scene would agree: spatial
//    relations hold by at least kRelationMargin and every other candidate fails by as much;
//    "closest"/"farthest" win by kDistanceGap; "biggest"/"smallest" by the factor kBignessRatio.
//  * Only clear references are generated (unique_references, simplest_reference).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vla/sim/worlds/tabletop/tabletop_scene.h"

namespace vla::sim::tabletop {

inline constexpr double kRelationMargin = 0.03;  // metres
inline constexpr double kDistanceGap = 0.03;     // metres
inline constexpr double kBignessRatio = 1.25;    // volume proxy (size² × height)

enum class Relation { kNone, kLeftOf, kRightOf, kInFrontOf, kBehind, kClosestTo, kFarthestFrom };
enum class Superlative { kNone, kBiggest, kSmallest };

// Which kind of wording a reference is, from plainest to most inferential.
enum class ReferenceForm {
  kKind,         // "the sponge" (the only one of its kind)
  kColourKind,   // "the red cube", "the red block"
  kColourOnly,   // "the red object"
  kSuperlative,  // "the biggest cylinder", "the smallest red cube"
  kNegation,     // "the cube that is not blue"
  kRelational,   // "the cube left of the bowl", "the object closest to the bin"
};

struct Reference {
  std::string category;    // kind, "block" or "object"
  std::string colour;      // "" = any colour
  std::string not_colour;  // "" = no negation
  Superlative superlative = Superlative::kNone;
  Relation relation = Relation::kNone;
  std::string anchor_category;  // a kind; used when relation != kNone
  std::string anchor_colour;    // "" when the kind alone names the anchor

  ReferenceForm form() const;
  bool operator==(const Reference&) const = default;
};

// "the <colour> <category>" (colour may be empty).
Reference make_reference(const std::string& category, const std::string& colour = "");

// The part of the table where objects are placed (robot frame, metres). Layout words ("on the
// left", "near the robot") split it into thirds; push targets must stay inside it.
struct Workspace {
  double x_min = 0.0, x_max = 0.0;
  double y_min = 0.0, y_max = 0.0;
};
// The arm's workspace, the default everywhere: the box around the reach region object centres
// are sampled in (tabletop_layout.h), so "near"/"far"/"left"/"right" split the reachable table.
Workspace arm_workspace();

bool in_category(const TabletopObject& object, const std::string& category);
bool is_container(const TabletopObject& object);
// Volume proxy used by "biggest"/"smallest": size_m² × height_m.
double bigness(const TabletopObject& object);
// The object's centre lies within the container's opening (horizontal distance < radius).
bool is_inside(const TabletopObject& object, const TabletopObject& container);
// Index of the container holding `index`, or -1.
int container_of(const TabletopScene& scene, int index);

// Objects the reference picks out (indices into scene.objects, scene order). Throws vla::Error
// (invalid argument) for an unknown category.
std::vector<int> resolve(const TabletopScene& scene, const Reference& reference);
// resolve() == {index} and every margin in the header comment holds.
bool is_clear(const TabletopScene& scene, const Reference& reference, int index);

// English for a reference, e.g. "the red cube left of the bowl". `style` picks among synonyms
// ("largest"/"biggest", "to the left of"/"left of", …); style 0 is the canonical wording.
std::string describe(const Reference& reference, int style = 0);
// How many synonym styles the task families draw describe() wordings from.
inline constexpr int kDescribeStyles = 3;
// The noun for a category ("tape" → "tape", style 1 → "roll of tape") and its plural.
std::string noun(const std::string& category, int style = 0);
std::string plural(const std::string& category);
// "a red cube", "an orange sponge": the indefinite form used in captions and answers.
std::string indefinite(const TabletopObject& object);

// Every clear reference to scene.objects[index] (all forms; the anchor of a relation is any other
// object named by its kind or colour + kind). Deterministic order.
std::vector<Reference> unique_references(const TabletopScene& scene, int index);
// The plainest clear reference: kind alone, else colour + kind, else colour alone, else any
// other form; nullopt if the object cannot be singled out at all.
std::optional<Reference> simplest_reference(const TabletopScene& scene, int index);

}  // namespace vla::sim::tabletop
