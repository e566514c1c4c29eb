# ROS 2 bridge suites (label ros2), loopback only: every test process claims a DDS domain of its
# own in [110, 199] (an flock per id, ros2_test_util.h) with shared-memory / 127.0.0.1
# transports, so parallel runs never cross and nothing leaves the machine.
#   ros2_tests     — names, QoS, conversions, the wire (literal ROS 2 names), Ros2Robot on an
#                    injected clock, SimBridge over nav + Ros2Robot in one process, SimBridge
#                    over tabletop driven by the scripted expert's JointTrajectory
#   ros2_two_process — `vla ros2-sim` and `vla serve --robot ros2` as two processes with the
#                    trained policy, and `vla ros2-sim --task tabletop` / `--task probe` driven
#                    from the test process (only when the vla binary and models/nav_demo exist)
if(NOT TARGET vla_ros2)
  return()
endif()
file(GLOB ros2_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(REMOVE_ITEM ros2_tests ${CMAKE_CURRENT_SOURCE_DIR}/two_process_test.cpp)
vla_add_test(ros2_tests MODULE ros2 SOURCES ${ros2_tests} LIBS vla_ros2)

if(TARGET vla AND TARGET vla_serve AND EXISTS ${PROJECT_SOURCE_DIR}/models/nav_demo/config.json)
  vla_add_test(ros2_two_process_tests MODULE ros2
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/two_process_test.cpp LIBS vla_ros2 vla_data)
  target_compile_definitions(ros2_two_process_tests PRIVATE
    VLA_BINARY="$<TARGET_FILE:vla>"
    VLA_NAV_DEMO="${PROJECT_SOURCE_DIR}/models/nav_demo")
  add_dependencies(ros2_two_process_tests vla)
endif()
