#include "vla/sim/worlds/nav/instructions.h"

#include <map>

#include "vla/core/error.h"
#include "vla/core/rng.h"

namespace vla::sim::nav {
namespace {

const std::vector<std::string> kBall = {
    "Go to the ball slowly.",
    "Go to the ball as fast as you can.",
    "Find the ball.",
    "Head over to that ball for me when it's safe.",
    "Drive to the soccer ball.",
    "Can you go to the ball immediately.",
    "Go over to that ball immediately.",
    "Roll to the ball when it's safe.",
    "Approach the ball immediately.",
    "Go pick up the ball (if possible) now.",
    "Look around until you see the ball, then go to it.",
    "Move toward the football.",
    "Navigate to the soccer ball.",
    "Please get close to the ball.",
    "Search for the ball and drive up to it.",
    "Where is the ball? Go there.",
    "Take me to the ball.",
    "Locate the soccer ball and approach it.",
    "Drive over to the black and white ball.",
    "Go find the football on the floor.",
    "Make your way to the ball.",
    "Head toward the ball, please.",
    "Find the soccer ball in this room and stop next to it.",
    "Get to the ball carefully.",
    "Turn until you spot the ball, then move to it.",
    "I need you next to the ball.",
    "Go to where the ball is.",
    "Explore the room until you find the ball.",
    "Drive up to the ball and stop in front of it.",
    "Seek out the soccer ball.",
    "Move to the ball without hitting anything.",
    "Go and stand by the football.",
    "Approach the soccer ball slowly.",
    "Could you drive to the ball?",
    "Find the ball and park beside it.",
    "Go to the nearest ball.",
    "Navigate over to the football.",
    "Hunt for the ball and move in its direction.",
    "Go toward the round black and white ball.",
    "Reach the soccer ball.",
    "Drive to the ball right away.",
    "Look for the ball and go to it.",
    "Move closer to the ball.",
    "Try to find the ball and get near it.",
    "Go see the ball.",
    "Please navigate to the ball on the floor.",
    "Spin around until the ball is in view, then drive to it.",
    "Head for the football.",
};

const std::vector<std::string> kMedkit = {
    "Find the medical kit.",
    "Move around until you see a medical kit.",
    "Identify and go to the medical kit.",
    "Hunt for the medical kit and move in its direction.",
    "Explore the surroundings for a medical kit.",
    "Search and move toward the medical kit.",
    "If you see a medical kit, approach it.",
    "Move until the medical kit is detected.",
    "Search for a medical kit nearby.",
    "Look for a medical kit and go to it.",
    "Explore until the medical kit is in view.",
    "Go to the first aid kit.",
    "Bring yourself to the medkit.",
    "Navigate to the white box with the red cross.",
    "Drive to the first-aid box.",
    "Find the medkit and stop in front of it.",
    "Locate the medical kit quickly.",
    "Head over to the first aid kit.",
    "Go toward the medical supplies box.",
    "Approach the medkit carefully.",
    "Where is the medical kit? Drive to it.",
    "Take me to the first aid kit.",
    "Please go to the medical kit.",
    "Turn until you spot the medical kit, then move to it.",
    "I need the first aid kit; go to it.",
    "Get close to the medkit.",
    "Move to the box marked with a red cross.",
    "Seek out the medical kit in this room.",
    "Drive up to the first aid box and stop.",
    "Go find the emergency kit.",
    "Make your way to the medical kit.",
    "Navigate toward the medkit without bumping into anything.",
    "Could you drive over to the medical kit?",
    "Look around for the first aid kit and approach it.",
    "Go to the medical kit as fast as you can.",
    "Head to the medkit slowly.",
    "Reach the first aid kit.",
    "Go and stand next to the medical kit.",
    "Search the room for the medkit.",
    "Move toward the white medical case.",
    "Locate the first-aid kit and get near it.",
    "Drive to the medical kit right away.",
    "Find where the medkit is and go there.",
    "Go to the red cross kit.",
    "Approach the first aid supplies.",
    "Please navigate to the medical kit on the floor.",
    "Spin around until the medical kit is visible, then go to it.",
    "Head for the medkit.",
};

const std::vector<std::string> kTrashBin = {
    "Move to locate the nearest trash bin.",
    "Find the nearest waste bin and go there.",
    "Find the closest trash discard point and go there.",
    "Drive to the closest waste disposal unit.",
    "Go to the closest trash disposal station.",
    "Proceed toward the nearest trash collection bin.",
    "Go toward the closest trash disposal station.",
    "Go to the closest trash can.",
    "Move toward the closest trash disposal unit.",
    "Go toward the closest trash repository.",
    "Navigate towards the closest garbage can.",
    "Find the trash bin.",
    "Head over to the garbage bin.",
    "Drive to the waste basket.",
    "Take me to the rubbish bin.",
    "Locate the trash can and approach it.",
    "Go to the bin.",
    "Search for the trash bin and drive up to it.",
    "Where is the garbage can? Go there.",
    "Please go to the waste bin.",
    "Turn until you spot the trash can, then move to it.",
    "Get close to the trash bin.",
    "Make your way to the dustbin.",
    "Seek out the nearest litter bin.",
    "Navigate to the trash bin without hitting anything.",
    "Approach the garbage bin slowly.",
    "Could you drive over to the trash can?",
    "Drive up to the waste container and stop.",
    "Go and stand next to the trash bin.",
    "Find the rubbish bin in this room.",
    "Head toward the garbage can as fast as you can.",
    "Look for the trash can and go to it.",
    "Reach the waste bin.",
    "Move closer to the trash bin.",
    "Explore until the trash can is in view.",
    "Find where the bin is and go there.",
    "Go toward the nearest waste receptacle.",
    "Drive to the trash bin right away.",
    "Hunt for the garbage bin and move in its direction.",
    "Go over to the wastebasket.",
    "Locate the nearest rubbish container and get near it.",
    "Spin around until the trash bin is in view, then drive to it.",
    "Head for the trash can.",
    "Please navigate to the garbage bin.",
    "Approach the nearest trash receptacle.",
    "Go find the bin for waste.",
    "Move to the trash bin carefully.",
    "Navigate to the closest waste bin.",
};

const ParaphraseSplits& splits_for(const std::string& target) {
  static const std::map<std::string, ParaphraseSplits> table = {
      {"ball", make_paraphrase_splits(kBall)},
      {"medkit", make_paraphrase_splits(kMedkit)},
      {"trash_bin", make_paraphrase_splits(kTrashBin)},
  };
  const auto it = table.find(target);
  if (it == table.end()) {
    throw_invalid_argument("no instructions for target '" + target +
                           "'; known: ball, medkit, trash_bin");
  }
  return it->second;
}

}  // namespace

const std::vector<std::string>& instructions(const std::string& target, InstructionSplit split) {
  return splits_for(target).get(split);
}

const std::string& sample_instruction(const std::string& target, InstructionSplit split,
                                      std::uint64_t seed) {
  const auto& list = instructions(target, split);
  Rng rng(mix_seed(seed, 0x1D5));
  return list[static_cast<std::size_t>(
      rng.uniform_int(0, static_cast<std::int64_t>(list.size()) - 1))];
}

}  // namespace vla::sim::nav
