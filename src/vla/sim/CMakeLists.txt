# vla_sim: MuJoCo wrapper, offscreen renderer (OSMesa, no display), Env, worlds and experts.
# Torch-free by design: the simulator runs in processes that never load libtorch.
file(GLOB_RECURSE sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vla_sim STATIC ${sim_sources})
target_link_libraries(vla_sim
  PUBLIC vla_core mujoco::mujoco
  PRIVATE ${OSMESA_LIBRARY} vla_warnings)
# Sound (the tabletop bell task's microphone) comes from vla_audio when it is configured; a
# build without it still has every world, and the bell family says what is missing.
if(TARGET vla_audio)
  target_link_libraries(vla_sim PUBLIC vla_audio)
  target_compile_definitions(vla_sim PRIVATE VLA_SIM_HAS_AUDIO=1)
endif()
