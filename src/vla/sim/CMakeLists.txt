# vla_sim: MuJoCo wrapper, offscreen renderer (OSMesa, no display), Env, worlds and experts.
# Torch-free by design: the simulator runs in processes that never load libtorch.
file(GLOB_RECURSE sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# Test-only worlds (worlds/probe: the proof that a world is one folder + one registry line).
option(VLA_TEST_WORLDS "Build and register the test-only worlds (sim/worlds/probe)" ON)
if(NOT VLA_TEST_WORLDS)
  list(FILTER sim_sources EXCLUDE REGEX "/worlds/probe/")
endif()
add_library(vla_sim STATIC ${sim_sources})
if(VLA_TEST_WORLDS)
  target_compile_definitions(vla_sim PRIVATE VLA_TEST_WORLDS=1)
endif()
target_link_libraries(vla_sim
  PUBLIC vla_core mujoco::mujoco
  PRIVATE ${OSMESA_LIBRARY} vla_warnings)
# Sound (the tabletop bell task's microphone) comes from vla_audio when it is configured; a
# build without it still has every world, and the bell family says what is missing.
if(TARGET vla_audio)
  target_link_libraries(vla_sim PUBLIC vla_audio)
  target_compile_definitions(vla_sim PRIVATE VLA_SIM_HAS_AUDIO=1)
endif()
