#include "vla/sim/worlds/tabletop/tabletop_instructions.h"

#include <array>
#include <cctype>
#include <cmath>

#include "vla/core/error.h"
#include "vla/sim/worlds/tabletop/tabletop_instruct_families.h"

namespace vla::sim::tabletop {
namespace {

// Plain colour + kind references: the everyday ways of asking for a transfer.
const std::vector<std::string> kPickPlace = {
    "Put {object} in {place}.",
    "Pick up {object} and drop it into {place}.",
    "Place {object} inside {place}.",
    "Move {object} into {place}.",
    "Could you put {object} in {place}?",
    "Grab {object} and put it in {place}.",
    "I want {object} in {place}.",
    "Take {object} and place it in {place}.",
    "Drop {object} into {place}, please.",
    "Please transfer {object} to {place}.",
    "Get {object} into {place}.",
    "Lift {object} and set it down in {place}.",
    "{object} belongs in {place}; put it there.",
    "Would you mind moving {object} into {place}?",
    "Stick {object} in {place}.",
    "Pop {object} into {place}.",
    "Go ahead and put {object} in {place}.",
    "Can you place {object} in {place} for me?",
    "Your job is to put {object} in {place}.",
    "Relocate {object} to {place}.",
    "Pick {object} up and put it into {place}.",
    "Deposit {object} in {place}.",
    "Make sure {object} ends up in {place}.",
    "Load {object} into {place}.",
    "Put {object} into {place} now.",
    "Carefully place {object} in {place}.",
    "I'd like you to drop {object} in {place}.",
    "Find {object} and put it in {place}.",
    "Toss {object} into {place}.",
    "Move {object} over to {place} and let go of it there.",
    "Collect {object} and leave it in {place}.",
    "Please put {object} in {place}.",
    "Bring {object} to {place} and drop it in.",
    "{object} should go into {place}.",
    "Get {object} and stash it in {place}.",
    "Grasp {object}, then release it above {place}.",
    "Could you please pick up {object} and put it in {place}?",
    "Set {object} down inside {place}.",
    "Store {object} in {place}.",
    "Put {object} away in {place}.",
    "Take {object} over to {place} and drop it there.",
    "Would you place {object} into {place}?",
    "Shift {object} into {place}.",
    "Pick up {object}; it goes in {place}.",
    "Let's get {object} into {place}.",
    "Transfer {object} into {place}.",
    "Hey robot, put {object} in {place}.",
    "Place {object} in {place} gently.",
};

// Attribute references ("the biggest cylinder", "the block that is not blue"): wordings that
// invite choosing among similar objects.
const std::vector<std::string> kAttribute = {
    "Put {object} in {place}.",
    "Pick out {object} and drop it in {place}.",
    "Choose {object} and place it into {place}.",
    "Select {object} and move it to {place}.",
    "Look for {object}, then put it in {place}.",
    "Of everything on the table, take {object} and put it in {place}.",
    "I only want {object} in {place}.",
    "Find {object} and drop it into {place}.",
    "Single out {object} and place it in {place}.",
    "Please move {object} into {place}.",
    "Grab {object}, nothing else, and put it in {place}.",
    "Could you pick {object} and set it in {place}?",
    "Identify {object} and transfer it to {place}.",
    "It's {object} that goes in {place}.",
    "Take {object} and leave it in {place}.",
    "Spot {object} and move it over to {place}.",
    "From the objects in front of you, put {object} in {place}.",
    "Go for {object} and drop it into {place}.",
    "Pick up {object} and put it inside {place}.",
    "Can you find {object} and place it in {place}?",
    "Lift {object} and lower it into {place}.",
    "Make sure {object} is the one you put in {place}.",
    "Get {object} and deposit it in {place}.",
    "Just {object}, please: into {place}.",
    "I'd like {object} moved into {place}.",
    "Fetch {object} and drop it in {place}.",
    "Pick {object} and put it in {place}, please.",
    "Carefully choose {object} and place it in {place}.",
    "Locate {object}; then put it in {place}.",
    "Would you put {object} into {place}?",
    "Work out which one is {object} and drop it in {place}.",
    "Move {object} to {place}.",
    "Put {object}, and only that one, in {place}.",
    "Take hold of {object} and set it down in {place}.",
    "Pick out {object} from the rest and put it in {place}.",
    "Drop {object} in {place}.",
    "Please grab {object} and load it into {place}.",
    "Can you get {object} into {place}?",
    "Choose {object} and release it over {place}.",
    "Place {object} in {place}.",
    "Your task: put {object} in {place}.",
    "Find {object} among the objects and move it into {place}.",
    "I need {object} in {place}.",
    "Pick up {object} and put it into {place}.",
    "Go get {object} and put it in {place}.",
    "Separate {object} from the others by putting it in {place}.",
    "Hey, put {object} inside {place}.",
    "Reach for {object} and place it in {place}.",
};

// Relational references ("the cube left of the bowl"): wordings that point at a location.
const std::vector<std::string> kRelational = {
    "Put {object} in {place}.",
    "Pick up {object} and place it in {place}.",
    "Move {object} into {place}.",
    "Take {object} and drop it into {place}.",
    "See {object}? Put it in {place}.",
    "Grab {object} and put it in {place}.",
    "Could you move {object} to {place}?",
    "Look at where things are and put {object} in {place}.",
    "Find {object} and place it into {place}.",
    "Please pick up {object} and drop it in {place}.",
    "Locate {object} and transfer it to {place}.",
    "Put {object} inside {place}, please.",
    "I want {object} moved to {place}.",
    "Go to {object} and put it in {place}.",
    "Take {object} over to {place}.",
    "Can you pick up {object} and put it in {place}?",
    "Check the layout, then move {object} into {place}.",
    "Lift {object} and put it in {place}.",
    "Place {object} in {place}.",
    "Get {object} into {place}.",
    "Drop {object} in {place}.",
    "Would you put {object} into {place}?",
    "Reach over to {object} and place it in {place}.",
    "Pick {object} and set it down inside {place}.",
    "Please move {object} over to {place}.",
    "Carry {object} to {place} and let it go there.",
    "Take hold of {object}, then drop it in {place}.",
    "Find {object}; it needs to go in {place}.",
    "I'd like you to put {object} in {place}.",
    "Move {object} and put it inside {place}.",
    "Collect {object} and put it in {place}.",
    "Grab {object} and drop it into {place}.",
    "Pick up {object} and bring it to {place}.",
    "Can you get {object} into {place}?",
    "{object} needs to go in {place}.",
    "Put {object} into {place}, thanks.",
    "Go get {object} and place it in {place}.",
    "Deposit {object} in {place}.",
    "Please take {object} and leave it in {place}.",
    "Transfer {object} to {place}.",
    "Your job: move {object} into {place}.",
    "Shift {object} into {place}.",
    "Work out which object is {object}, then put it in {place}.",
    "Pick up {object}, then put it down in {place}.",
    "Relocate {object} into {place}.",
    "Could you please drop {object} into {place}?",
    "Set {object} in {place}.",
    "Hey robot, move {object} into {place}.",
};

// Two imperative clauses joined in order.
const std::vector<std::string> kTwoStep = {
    "{first}, then {second}.",
    "First {first}, and after that {second}.",
    "{first}. Once that's done, {second}.",
    "Please {first} and then {second}.",
    "{first}; next, {second}.",
    "I need two things: {first}, and then {second}.",
    "Begin with this: {first}. Then {second}.",
    "{first}, and when you're finished, {second}.",
    "Could you {first} and afterwards {second}?",
    "Step one: {first}. Step two: {second}.",
    "{first} first; after that, {second}.",
    "Do this in order: {first}, then {second}.",
    "{first}. After you've done that, {second}.",
    "Please {first}. Next, {second}.",
    "I'd like you to {first} and then {second}.",
    "Your task is to {first} and then {second}.",
    "{first}, and right after that, {second}.",
    "To start, {first}; then {second}.",
    "Two steps: {first}; {second}.",
    "{first}. Then, {second}.",
    "Can you {first}, and then {second}?",
    "{first}. When that's done, {second}.",
    "Go ahead and {first}; afterwards, {second}.",
    "First, {first}. Second, {second}.",
    "{first}, followed by this: {second}.",
    "Would you {first} and then {second}?",
    "{first}, and only then {second}.",
    "Start by doing this: {first}. Finish with this: {second}.",
    "{first}. After that, {second}.",
    "Please {first}, then {second}.",
    "{first} and, once it's done, {second}.",
    "First things first: {first}. Then {second}.",
    "{first}; when you've done that, {second}.",
    "Let's {first} and then {second}.",
    "{first}. Next up: {second}.",
    "Could you please {first}, then {second}?",
    "{first}, then, as a second step, {second}.",
    "Do two things, in this order: {first}, and {second}.",
    "{first}. Afterwards, {second}.",
    "Hey robot, {first} and then {second}.",
    "{first}, and next {second}.",
    "Make sure you {first} before you {second}.",
    "{first}. Once you have, {second}.",
    "Please start: {first}. Then finish: {second}.",
    "{first}; then {second}, please.",
    "I want you to {first} and afterwards {second}.",
    "{first}. Lastly, {second}.",
    "Here's the plan: {first}, then {second}.",
};

// A situation, then a request for "something" that fits it.
const std::vector<std::string> kContext = {
    "{situation} Hand me {want}.",
    "{situation} Could you give me {want}?",
    "{situation} I need {want}; put it in {place}.",
    "{situation} Can you pass me {want}?",
    "{situation} Please get me {want}.",
    "{situation} Put {want} in {place} for me.",
    "{situation} Would you hand me {want}?",
    "{situation} Bring me {want}, please.",
    "{situation} Find me {want}.",
    "{situation} Place {want} in {place}.",
    "{situation} I could use {want}.",
    "{situation} Do you have {want}? Hand it over.",
    "{situation} Get {want} and drop it in {place}.",
    "{situation} Give me {want}, please.",
    "{situation} Pass {want} over to me.",
    "{situation} Can I have {want}?",
    "{situation} Could you put {want} into {place}?",
    "{situation} Please pass me {want}.",
    "{situation} I'd love {want}.",
    "{situation} Grab {want} and leave it in {place}.",
    "{situation} Look for {want} and give it to me.",
    "{situation} Would you get me {want}?",
    "{situation} Move {want} into {place}.",
    "{situation} Fetch me {want}.",
    "{situation} Help me out with {want}.",
    "{situation} Can you find {want} for me?",
    "{situation} Pick up {want} and put it in {place}.",
    "{situation} Hand over {want}.",
    "{situation} Get me {want}, would you?",
    "{situation} Please put {want} in {place}.",
    "{situation} I'm going to need {want}.",
    "{situation} Could you fetch {want}?",
    "{situation} Please hand me {want}.",
    "{situation} Drop {want} into {place}, please.",
    "{situation} Give me {want}.",
    "{situation} Pass me {want}, please.",
    "{situation} I'd like {want}.",
    "{situation} Would you pass me {want}?",
    "{situation} Could you leave {want} in {place}?",
    "{situation} Can you get me {want}?",
    "{situation} Bring {want} over here.",
    "{situation} Is there {want}? Hand it to me.",
    "{situation} Find {want} and pass it to me.",
    "{situation} Set {want} down in {place}.",
    "{situation} What I need now is {want}.",
    "{situation} Help me: hand me {want}.",
    "{situation} Quick, pass me {want}.",
    "{situation} I need {want}.",
};

// Seed 003 §3.2.4: act only after a bell rings.
const std::vector<std::string> kBell = {
    "If the bell rings, pick up {object} and put it in {place}.",
    "When you hear the bell, put {object} in {place}.",
    "Wait for the bell; then move {object} into {place}.",
    "Stay still until the bell rings, then drop {object} in {place}.",
    "Only if a bell rings, place {object} in {place}.",
    "Listen for the bell. When it rings, put {object} into {place}.",
    "If you hear a bell, take {object} and drop it in {place}.",
    "As soon as the bell rings, pick up {object} and place it in {place}.",
    "Do nothing unless the bell rings; if it does, put {object} in {place}.",
    "Once the bell sounds, move {object} to {place}.",
    "The bell is your cue: when it rings, put {object} in {place}.",
    "On the bell, drop {object} into {place}.",
    "If the bell goes off, put {object} in {place}.",
    "Keep still, and when the bell rings, place {object} in {place}.",
    "When the bell rings, grab {object} and drop it into {place}.",
    "Should the bell ring, put {object} in {place}.",
    "After the bell rings, pick up {object} and put it into {place}.",
    "Hold on until you hear the bell, then put {object} in {place}.",
    "Pick up {object} and put it in {place}, but only if the bell rings.",
    "Put {object} in {place} when the bell rings.",
    "If a bell sounds, move {object} into {place}; otherwise stay still.",
    "Listen: if the bell rings, drop {object} in {place}.",
    "Wait until the bell rings and then place {object} in {place}.",
    "Don't move until the bell rings; then put {object} in {place}.",
    "When the bell chimes, put {object} into {place}.",
    "If you hear the bell ring, take {object} to {place}.",
    "The moment the bell rings, drop {object} into {place}.",
    "Bell rings, {object} goes in {place}. No bell, no move.",
    "If the bell rings, put {object} in {place}. If not, do nothing.",
    "Wait for a bell, then pick up {object} and place it in {place}.",
    "Only after hearing the bell should you put {object} in {place}.",
    "When the bell rings, move {object} over to {place}.",
    "Should you hear a bell, pick up {object} and drop it in {place}.",
    "If the bell rings, your job is to put {object} in {place}.",
    "Listen for a bell; if it rings, place {object} into {place}.",
    "Remain still unless the bell rings, then put {object} in {place}.",
    "In case the bell rings, put {object} into {place}.",
    "Upon hearing the bell, pick up {object} and put it in {place}.",
    "When a bell rings, take {object} and put it into {place}.",
    "Put {object} in {place} once you hear the bell.",
    "If there is a bell, drop {object} in {place}; ignore every other sound.",
    "Wait quietly; if the bell rings, move {object} to {place}.",
    "The bell means go: pick up {object} and put it in {place}.",
    "If and only if the bell rings, put {object} in {place}.",
    "Pay attention to the bell. If it rings, place {object} in {place}.",
    "As soon as you hear the bell, drop {object} into {place}.",
    "Do not act before the bell; after it rings, put {object} in {place}.",
    "If the bell rings, please put {object} in {place}.",
};

const std::vector<std::string> kInstructionFamilies = {"pick_place", "attribute", "relational",
                                                       "two_step",   "context",   "bell"};

const ParaphraseSplits& splits_for(const std::string& family) {
  static const std::map<std::string, ParaphraseSplits> table = {
      {"pick_place", make_paraphrase_splits(kPickPlace)},
      {"attribute", make_paraphrase_splits(kAttribute)},
      {"relational", make_paraphrase_splits(kRelational)},
      {"two_step", make_paraphrase_splits(kTwoStep)},
      {"context", make_paraphrase_splits(kContext)},
      {"bell", make_paraphrase_splits(kBell)},
  };
  check_family(family);
  return table.at(family);
}

}  // namespace

const std::vector<std::string>& task_families() {
  return kInstructionFamilies;
}

void check_family(const std::string& family) {
  for (const std::string& f : kInstructionFamilies) {
    if (f == family) return;
  }
  if (is_instruct_family(family)) return;
  throw_invalid_argument("tabletop: unknown task family '" + family +
                         "'; known: pick_place, attribute, relational, two_step, context, bell "
                         "(and the evaluation families negation, tool_use, subtask, novel_combo)");
}

const std::vector<std::string>& paraphrase_templates(const std::string& family,
                                                     InstructionSplit split) {
  if (const auto* instruct = instruct_templates(family, split)) return *instruct;
  return splits_for(family).get(split);
}

std::string fill_template(const std::string& text, const std::map<std::string, std::string>& slots,
                          bool capitalise) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (text[i] != '{') {
      out += text[i++];
      continue;
    }
    const std::size_t end = text.find('}', i);
    const std::string key = text.substr(i + 1, end == std::string::npos ? end : end - i - 1);
    const auto it = slots.find(key);
    if (end == std::string::npos || it == slots.end()) {
      throw_invalid_argument("tabletop instruction template '" + text +
                             "': no value for placeholder '{" + key + "}'");
    }
    out += it->second;
    i = end + 1;
  }
  if (capitalise && !out.empty())
    out[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(out[0])));
  return out;
}

const std::vector<std::string>& step_clauses(const std::string& verb) {
  static const std::vector<std::string> pick_place = {
      "put {object} in {target}", "place {object} into {target}", "drop {object} in {target}",
      "move {object} to {target}", "pick up {object} and put it in {target}"};
  static const std::vector<std::string> stack = {
      "stack {object} on {target}", "put {object} on top of {target}",
      "place {object} onto {target}", "set {object} on {target}",
      "stack {object} on top of {target}"};
  static const std::vector<std::string> push = {
      "push {object} {direction}", "slide {object} {direction}", "nudge {object} {direction}",
      "shove {object} {direction}", "give {object} a push {direction}"};
  if (verb == "pick_place") return pick_place;
  if (verb == "stack") return stack;
  if (verb == "push") return push;
  throw_invalid_argument("tabletop: no clauses for step verb '" + verb +
                         "'; expected pick_place, stack or push");
}

std::string direction_phrase(double dx, double dy, int style) {
  auto pick = [style](std::array<const char*, 2> words) {
    return std::string(words[static_cast<std::size_t>(style) % 2]);
  };
  if (std::abs(dx - 1) < 1e-9 && std::abs(dy) < 1e-9) return pick({"away from you", "forward"});
  if (std::abs(dx + 1) < 1e-9 && std::abs(dy) < 1e-9)
    return pick({"toward you", "back toward you"});
  if (std::abs(dx) < 1e-9 && std::abs(dy - 1) < 1e-9) return pick({"to the left", "leftward"});
  if (std::abs(dx) < 1e-9 && std::abs(dy + 1) < 1e-9) return pick({"to the right", "rightward"});
  throw_invalid_argument("tabletop: push direction must be a unit axis (+x, -x, +y or -y)");
}

const std::vector<ContextNeed>& context_needs() {
  static const std::vector<ContextNeed> needs = {
      {"spill",
       "sponge",
       {"I spilled my coffee all over the table.", "Oops, I knocked over a glass of water.",
        "There's juice everywhere.", "Something sticky just spilled here.", "My tea tipped over."},
       {"something{c} to clean it up", "something{c} to wipe the table with",
        "anything{c} that soaks up liquid", "something{c} I can mop this up with"}},
      {"seal",
       "tape",
       {"I need to seal this cardboard box.", "The cover of my book is torn.",
        "I'm wrapping a present.", "This poster keeps falling off the wall.",
        "The lid of this box won't stay shut."},
       {"something{c} sticky to hold it together", "something{c} I can seal it with",
        "something{c} adhesive", "anything{c} that sticks"}},
      {"roll",
       "cylinder",
       {"I'm rolling out pizza dough.", "I want to flatten this clay.",
        "I need to roll out some pastry.", "These cookies need thin dough."},
       {"something{c} I can roll", "something{c} round and long to roll it with",
        "something{c} shaped like a rolling pin", "anything{c} that rolls"}},
      {"stack",
       "cube",
       {"I'm building a tower.", "My kid wants to play a dice game.",
        "I need a paperweight with flat sides.", "I want to prop up my phone."},
       {"something{c} with flat square faces", "something{c} boxy I can stack",
        "something{c} shaped like a die", "anything{c} with six equal sides"}},
  };
  return needs;
}

const ContextNeed& context_need_for(const std::string& kind) {
  for (const ContextNeed& n : context_needs()) {
    if (n.kind == kind) return n;
  }
  throw_invalid_argument("tabletop: no context request implies kind '" + kind +
                         "'; covered: sponge, tape, cylinder, cube");
}

}  // namespace vla::sim::tabletop
