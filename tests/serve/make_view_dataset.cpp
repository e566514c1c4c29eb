// make_view_dataset DIR: writes view_dataset.h's dataset (two episodes, a frame set, a QA set)
// into DIR, for the browser test of `vla view` (tests/web/view_e2e.mjs).
#include <filesystem>
#include <iostream>

#include "view_dataset.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_view_dataset DIR\n";
    return 2;
  }
  try {
    std::filesystem::remove_all(argv[1]);
    vla::serve::testing::write_view_dataset(argv[1]);
  } catch (const std::exception& e) {
    std::cerr << "make_view_dataset: " << e.what() << "\n";
    return 1;
  }
  std::cout << "make_view_dataset: wrote " << argv[1] << "\n";
  return 0;
}
