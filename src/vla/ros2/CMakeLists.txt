# vla_ros2: ROS 2 wire-compatible messaging over Fast-DDS (no ROS installation needed): message
# types generated from idl/ at build time, a Robot that drives a ROS 2 robot, and the simulator
# exposed as a ROS 2 robot (docs/ros2.md).
# Outside tools, Debian packages installed by scripts/setup: libfastrtps-dev (Fast-DDS 2.9, the
# middleware of ROS 2's default rmw_fastrtps), libfastcdr-dev, fastddsgen (the IDL compiler).
# A missing one fails configuration: ros2 is a default module, and a silently skipped module
# would hide a broken setup. Drop it with -DVLA_MODULES="..." to build without it.
find_program(FASTDDSGEN_PROGRAM fastddsgen)
find_package(fastcdr QUIET)
find_package(fastrtps QUIET)
if(NOT FASTDDSGEN_PROGRAM OR NOT fastrtps_FOUND OR NOT fastcdr_FOUND)
  message(FATAL_ERROR
    "ros2 module: fastddsgen, libfastrtps-dev or libfastcdr-dev is missing; run scripts/setup "
    "(it installs them), or leave ros2 out of VLA_MODULES")
endif()

# Message type support, generated (never committed): one fastddsgen run per ROS package. With
# -typeros2 the registered type names are ROS 2's (std_msgs::msg::dds_::String_); -cs lets
# "String" be a type name, as in rosidl's IDL. fastddsgen also writes code for every included
# IDL next to the package's own; only the package's own files are kept (copied out of the
# scratch directory), so each type is compiled exactly once.
set(idl_root ${PROJECT_SOURCE_DIR}/idl)
set(msgs_dir ${CMAKE_CURRENT_BINARY_DIR}/msgs)
file(GLOB_RECURSE idl_files CONFIGURE_DEPENDS ${idl_root}/*.idl)
file(GLOB idl_packages RELATIVE ${idl_root} ${idl_root}/*)
set(msgs_sources)
foreach(pkg IN LISTS idl_packages)
  file(GLOB pkg_idl CONFIGURE_DEPENDS ${idl_root}/${pkg}/msg/*.idl)
  if(NOT pkg_idl)
    continue()
  endif()
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen/${pkg})
  set(out_dir ${msgs_dir}/${pkg}/msg)
  set(outputs)
  set(copies)
  foreach(idl IN LISTS pkg_idl)
    get_filename_component(type ${idl} NAME_WE)
    foreach(suffix .h .cxx PubSubTypes.h PubSubTypes.cxx)
      list(APPEND outputs ${out_dir}/${type}${suffix})
      list(APPEND copies ${scratch}/${type}${suffix})
    endforeach()
    list(APPEND msgs_sources ${out_dir}/${type}.cxx ${out_dir}/${type}PubSubTypes.cxx)
  endforeach()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${scratch} ${out_dir}
    COMMAND ${FASTDDSGEN_PROGRAM} -replace -cs -typeros2 -I ${idl_root} -d ${scratch} ${pkg_idl}
    COMMAND ${CMAKE_COMMAND} -E copy ${copies} ${out_dir}
    DEPENDS ${idl_files}
    COMMENT "fastddsgen: ROS 2 message types of ${pkg}"
    VERBATIM)
endforeach()

# Generated code compiles without the project's warnings (it is not ours to fix).
add_library(vla_ros2_msgs OBJECT ${msgs_sources})
target_include_directories(vla_ros2_msgs PUBLIC ${msgs_dir})
target_link_libraries(vla_ros2_msgs PUBLIC fastrtps fastcdr)

file(GLOB ros2_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vla_ros2 STATIC ${ros2_sources} $<TARGET_OBJECTS:vla_ros2_msgs>)
# The generated headers are an implementation detail: public headers of this module name only
# libvla types; the module's .cpp files and its tests include the generated ones.
target_include_directories(vla_ros2 SYSTEM PUBLIC ${msgs_dir})
target_link_libraries(vla_ros2
  PUBLIC vla_runtime vla_core fastrtps fastcdr Threads::Threads
  PRIVATE vla_warnings)
add_dependencies(vla_ros2 vla_ros2_msgs)
