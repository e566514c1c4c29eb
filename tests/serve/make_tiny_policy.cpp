// serve_tiny_policy OUT_DIR [flow|json]: writes the tiny untrained test policy as a checkpoint,
// for the browser end-to-end test and for trying `vla serve` before a trained policy exists:
//   build/tests/serve/serve_tiny_policy /tmp/tiny && build/bin/vla serve --checkpoint /tmp/tiny
#include <filesystem>
#include <iostream>

#include "serve_fixture.h"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::cerr << "usage: serve_tiny_policy OUT_DIR [flow|json]\n";
    return 2;
  }
  try {
    std::filesystem::create_directories(argv[1]);
    vla::serve::testing::write_tiny_policy(argv[1], argc == 3 ? argv[2] : "flow");
  } catch (const std::exception& e) {
    std::cerr << "serve_tiny_policy: " << e.what() << "\n";
    return 1;
  }
  std::cout << "wrote " << argv[1] << "\n";
  return 0;
}
