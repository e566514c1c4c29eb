// serve_tiny_policy OUT_DIR [flow|json | --world WORLD]: writes the tiny untrained test policy as a
// checkpoint, for the browser end-to-end tests and for trying `vla serve` before a trained policy
// exists; --world shapes it for another world (world_policy.h):
//   build/tests/serve/serve_tiny_policy /tmp/tiny && build/bin/vla serve --checkpoint /tmp/tiny
//   build/tests/serve/serve_tiny_policy /tmp/tiny_arm --world tabletop
//   build/bin/vla serve --task tabletop --checkpoint /tmp/tiny_arm
#include <filesystem>
#include <iostream>
#include <string>

#include "serve_fixture.h"
#include "world_policy.h"

int main(int argc, char** argv) {
  const bool world = argc == 4 && std::string(argv[2]) == "--world";
  if (argc < 2 || (argc > 3 && !world)) {
    std::cerr << "usage: serve_tiny_policy OUT_DIR [flow|json | --world WORLD]\n";
    return 2;
  }
  try {
    std::filesystem::create_directories(argv[1]);
    if (world) {
      vla::serve::testing::write_world_policy(argv[1], argv[3]);
    } else {
      vla::serve::testing::write_tiny_policy(argv[1], argc == 3 ? argv[2] : "flow");
    }
  } catch (const std::exception& e) {
    std::cerr << "serve_tiny_policy: " << e.what() << "\n";
    return 1;
  }
  std::cout << "wrote " << argv[1] << "\n";
  return 0;
}
