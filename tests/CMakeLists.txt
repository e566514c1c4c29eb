# Test suites mirror src/vla/<module>; a suite joins once its folder has a CMakeLists.txt.
foreach(module IN LISTS VLA_MODULES ITEMS cli lint)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# Not a module: benchmark correctness checks, built with the harness `vla bench` uses.
if(TARGET vla_bench_harness AND TARGET vla)
  add_subdirectory(bench)
endif()
