# The `vla` executable: one file per subcommand, listed in commands.cpp.
file(GLOB vla_app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# ros2_sim.cpp (and serve's --robot ros2) need the ros2 module, which a build may leave out.
if(NOT TARGET vla_ros2)
  list(REMOVE_ITEM vla_app_sources ${CMAKE_CURRENT_SOURCE_DIR}/ros2_sim.cpp)
endif()
add_executable(vla ${vla_app_sources})
if(TARGET vla_ros2)
  target_compile_definitions(vla PRIVATE VLA_HAVE_ROS2)
endif()
target_link_libraries(vla PRIVATE vla_core_torch mujoco::mujoco CLI11::CLI11 vla_warnings ${CMAKE_DL_LIBS})
# Module libraries join the app as they appear.
foreach(lib vla_text vla_audio vla_nn vla_policy vla_sim vla_data vla_collect vla_train
            vla_eval vla_runtime vla_serve vla_ros2)
  if(TARGET ${lib})
    target_link_libraries(vla PRIVATE ${lib})
  endif()
endforeach()
# `vla bench` and tests/bench share bench/harness (added here: tests/ and bench/ come later).
if(TARGET vla_policy AND TARGET vla_text AND NOT TARGET vla_bench_harness)
  add_subdirectory(${PROJECT_SOURCE_DIR}/bench/harness ${PROJECT_BINARY_DIR}/bench_harness)
endif()
if(TARGET vla_bench_harness)
  target_link_libraries(vla PRIVATE vla_bench_harness)
endif()
vla_use_torch_pch(vla)
set_target_properties(vla PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
