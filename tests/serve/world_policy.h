// A tiny untrained flow policy shaped for a world (sim::World::features()): its "front" camera
// (or its first), its whole state, its first action space's values per step. Not trained: for
// running `vla serve --task <world>` end to end (UI, cameras, scene) before a checkpoint exists.
// Torch-free header (world_policy.cpp compiles into the fixture's torch translation units).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace vla::serve::testing {

// chunk_size 10 (configs/tabletop_flow.yaml's 10 × 7 for tabletop), 16×16 input images.
void write_world_policy(const std::filesystem::path& dir, const std::string& world,
                        std::uint64_t seed = 0);

// write_world_policy into this test process's temporary folder, once per world.
std::filesystem::path world_policy_dir(const std::string& world);

}  // namespace vla::serve::testing
