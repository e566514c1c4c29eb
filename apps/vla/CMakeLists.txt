# The `vla` executable: one file per subcommand, listed in commands.cpp.
file(GLOB vla_app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(vla ${vla_app_sources})
target_link_libraries(vla PRIVATE vla_core_torch mujoco::mujoco CLI11::CLI11 vla_warnings ${CMAKE_DL_LIBS})
# Module libraries join the app as they appear.
foreach(lib vla_text vla_audio vla_nn vla_policy vla_sim vla_data vla_train vla_eval
            vla_runtime vla_serve vla_ros2)
  if(TARGET ${lib})
    target_link_libraries(vla PRIVATE ${lib})
  endif()
endforeach()
vla_use_torch_pch(vla)
set_target_properties(vla PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
