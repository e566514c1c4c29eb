include(${CMAKE_CURRENT_LIST_DIR}/gtest_suites.cmake)

# vla_add_test(NAME module SOURCES ... [LIBS ...] [TORCH]): one GoogleTest binary for a module,
# each of its suites registered with CTest as `<binary>/<Suite>` (cmake/gtest_suites.cmake) and
# labelled by module so `ctest -L core` runs one module.
# Every test links vla_test_support (tests/support: torch-free shared helpers).
function(vla_add_test name)
  cmake_parse_arguments(ARG "TORCH" "MODULE" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} vla_test_support GTest::gtest GTest::gtest_main
                                        vla_warnings)
  if(ARG_TORCH)
    target_link_libraries(${name} PRIVATE vla_torch)
    vla_use_torch_pch(${name})
  endif()
  target_compile_definitions(${name} PRIVATE
    VLA_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    VLA_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  vla_register_gtest_suites(${name} ${ARG_MODULE})
endfunction()
