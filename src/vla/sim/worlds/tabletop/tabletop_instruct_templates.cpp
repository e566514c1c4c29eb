// Templates of the instruct families (tabletop_instruct_families.h) and the table of tool uses.
#include <map>

#include "vla/sim/worlds/tabletop/tabletop_held_out_combinations.h"
#include "vla/sim/worlds/tabletop/tabletop_instruct_families.h"

namespace vla::sim::tabletop {
namespace {

// {use} is a sentence from tool_uses(); {place} the container. The object is never named.
const std::vector<std::string> kToolUse = {
    "{use} Put the right tool for it in {place}.",
    "{use} Which of these would help? Drop it into {place}.",
    "{use} Find the thing for the job and place it in {place}.",
    "{use} Hand me what I need by putting it in {place}.",
    "{use} Pick the object that does this and put it in {place}.",
    "{use} Put whatever I should use in {place}.",
    "{use} Get me the right item; it goes in {place}.",
    "{use} Move the useful object into {place}.",
    "{use} Choose the tool for that and leave it in {place}.",
    "{use} What would you use? Put it into {place}.",
    "{use} Put the best tool for this in {place}, please.",
    "{use} Select what fits the task and drop it in {place}.",
    "{use} Bring the suitable object to {place}.",
    "{use} I need the right thing in {place}.",
    "{use} Could you put the tool I need in {place}?",
    "{use} Place the object meant for this in {place}.",
    "{use} Think about what works for that, then put it in {place}.",
    "{use} Grab the item that would do it and set it in {place}.",
    "{use} Please place the proper tool into {place}.",
    "{use} Put the one I'd use for that into {place}.",
    "{use} Get the thing that helps with it into {place}.",
    "{use} Which object is made for this? Put it in {place}.",
    "{use} Leave the right tool in {place} for me.",
    "{use} Figure out what I need and drop it into {place}.",
    "{use} Put what would work best in {place}.",
    "{use} Find something suited to it and put it in {place}.",
    "{use} Pass me the tool by placing it in {place}.",
    "{use} Please move the right object to {place}.",
    "{use} Set the item for this job in {place}.",
    "{use} Put the appropriate thing into {place}.",
    "{use} Could you choose the right tool and put it in {place}?",
    "{use} Drop the useful thing in {place}.",
    "{use} Put the object you'd use in {place}.",
    "{use} I'd like the right tool in {place}.",
    "{use} Take what's needed and put it in {place}.",
    "{use} Help me out: the tool for this goes in {place}.",
    "{use} Pick whatever suits the job and move it into {place}.",
    "{use} Put the matching tool in {place}.",
    "{use} Get the right object and leave it in {place}.",
    "{use} Can you put the thing for that in {place}?",
    "{use} Place what I should reach for in {place}.",
    "{use} Move the tool that fits into {place}.",
    "{use} Put the fitting object into {place}, please.",
    "{use} Find the object for this and store it in {place}.",
    "{use} Please drop the right thing into {place}.",
    "{use} Put the item that can do this in {place}.",
    "{use} Select the correct tool; it goes into {place}.",
    "{use} Put what's useful here into {place}.",
};

// {goal} states the finished tower top to bottom; the task is only its first move.
const std::vector<std::string> kSubtask = {
    "I want {goal}. Build it from the bottom up: do only the first move.",
    "The goal: {goal}. Make the first move toward it, nothing more.",
    "In the end I want {goal}. Start the tower from the bottom; do just the first step.",
    "Let's build this: {goal}. Do only the first stacking step.",
    "I'd like {goal}. What has to happen first? Do that.",
    "Eventually I want {goal}. Take the first step only.",
    "Here's the plan: {goal}. Begin at the bottom and do one move.",
    "Target layout: {goal}. Do the first stack and then stop.",
    "Build toward this: {goal}. One step, the first one.",
    "We want {goal}. Start with the move that must come first.",
    "My goal is {goal}. Do the first step of it.",
    "The finished tower: {goal}. Place only the first block.",
    "Set things up toward {goal}, but just do the first move.",
    "Picture this: {goal}. Make the first move to get there.",
    "We are building a tower with {goal}. Begin it from the base.",
    "Aim for {goal}. Do the step that has to come first.",
    "Work toward {goal}, starting from the bottom. Only the first move, please.",
    "Final state: {goal}. Perform the first step.",
    "I need {goal} eventually. For now, do the first move.",
    "The tower should end up with {goal}. Do its first step.",
    "Think about the order: {goal}. Do whatever comes first.",
    "Start building {goal}. One move only.",
    "To get {goal}, which move comes first? Make it.",
    "Goal: {goal}. Do step one.",
    "Plan a tower with {goal}, and carry out just the first step.",
    "Help me build a tower with {goal}. Just the first stacking move.",
    "Go for {goal}, bottom first. Do a single move.",
    "The end result should be {goal}. Start it off.",
    "Begin the tower: {goal}. Only the first placement.",
    "Our target is {goal}. What goes first? Do it.",
    "Make progress toward {goal}: do the first stack.",
    "I plan for {goal}. Do the first of the moves.",
    "Please start on this: {goal}. First move only.",
    "Build {goal}, from the bottom. Stop after one move.",
    "Eventually I'll want {goal}. Do the first stacking step now.",
    "Get the tower started: {goal}.",
    "Lay the groundwork for {goal}: the first move only.",
    "We're going for {goal}. Do the move that comes first.",
    "Consider the goal, {goal}, and perform its first step.",
    "Set up the base of the tower: {goal}. One move.",
    "Start from the bottom to end up with {goal}. First step only.",
    "The idea is {goal}. Do just what must come first.",
    "To reach {goal}, begin with the lowest block. Do the first move.",
    "Do the first step toward {goal}.",
    "I'm after {goal}. Make the first move and wait.",
    "First things first: {goal}. Do the opening move.",
    "Get going on {goal}. Only do step one.",
    "Your task starts a tower: {goal}. Do the first move only.",
};

const std::vector<std::string> kReasoningFamilies = {"negation", "tool_use", "subtask",
                                                     kNovelComboFamily};

}  // namespace

const std::vector<std::string>& instruct_families() {
  return kReasoningFamilies;
}

bool is_instruct_family(const std::string& family) {
  for (const std::string& f : kReasoningFamilies) {
    if (f == family) return true;
  }
  return false;
}

const std::vector<std::string>* instruct_templates(const std::string& family,
                                                   InstructionSplit split) {
  static const std::map<std::string, ParaphraseSplits> own = {
      {"tool_use", make_paraphrase_splits(kToolUse)},
      {"subtask", make_paraphrase_splits(kSubtask)},
  };
  if (family == "negation") return &paraphrase_templates("attribute", split);
  if (family == kNovelComboFamily) return &paraphrase_templates("pick_place", split);
  const auto it = own.find(family);
  return it == own.end() ? nullptr : &it->second.get(split);
}

const std::vector<ToolUse>& tool_uses() {
  // Uses, not properties (the context family says "something to clean it up"): the reader must
  // know what the object is for.
  static const std::vector<ToolUse> uses = {
      {kSponge,
       {"I need to scrub a burnt pan.", "The window needs washing.",
        "These dirty dishes need a wash.", "The kitchen counter needs wiping down.",
        "I want to wash the car."}},
      {kTape,
       {"This page of my notebook is ripped.", "I want to label this jar.",
        "The cable keeps slipping off the desk leg.", "I need to hang this drawing on the fridge.",
        "This envelope won't stay closed."}},
      {kCylinder,
       {"I need to crush some peppercorns.", "I want to press this dough flat.",
        "I have to smooth out this sheet of fondant.", "I need to grind some spices."}},
  };
  return uses;
}

}  // namespace vla::sim::tabletop
