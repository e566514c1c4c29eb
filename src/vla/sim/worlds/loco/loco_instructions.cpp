#include "vla/sim/worlds/loco/loco_instructions.h"

namespace vla::sim::loco {

std::vector<std::string> task_phrasings(LocoTask task, const std::string& side) {
  switch (task) {
    case LocoTask::kBagPacking:
      return {"put the bag in the container",
              "pack the bag into the box on the " + side,
              "take the bag off the shelf and drop it in the container",
              "place the bag inside the bin on your " + side,  // held out
              "grab the bag, step " + side + " and put it in the container",
              "move the bag from the shelf into the container",
              "pack the bag"};
    case LocoTask::kBoxLoading:
      return {"load the box onto the cart",
              "pick up the box and put it on the cart",
              "lift the box from the floor and place it on the cart to your " + side,
              "put the box on the trolley",  // held out
              "squat, grab the box and load it on the cart",
              "move the box onto the cart",
              "load the cart with the box"};
    case LocoTask::kCartPushing:
      return {"push the cart to the yellow mark",
              "push the cart forward and stop at the mark",
              "grab the cart's handle and push it to the mark",
              "wheel the trolley over to the yellow spot",  // held out
              "push the cart until it is on the mark",
              "take the cart to the mark on the floor",
              "move the cart onto the yellow mark"};
  }
  return {};
}

}  // namespace vla::sim::loco
