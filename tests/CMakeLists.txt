# Test suites mirror src/vla/<module>; a suite joins once its folder has a CMakeLists.txt.
# support/: the helpers shared by the suites (vla_test_support, vla_test_support_torch).
add_subdirectory(support)
foreach(module IN LISTS VLA_MODULES ITEMS cli lint)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# Not a module: benchmark correctness checks, built with the harness `vla bench` uses.
if(TARGET vla_bench_harness AND TARGET vla)
  add_subdirectory(bench)
endif()
