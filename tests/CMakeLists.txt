# Test suites mirror src/vla/<module>; a suite joins once its folder has a CMakeLists.txt.
# support/: the helpers shared by the suites (vla_test_support, vla_test_support_torch).
# Test code is glue around the library, which src/ compiles with the build's optimisation. At -Og
# a test translation unit compiles much faster (measured here: the serve_server_tests unity group
# 18.5 s against 35.0 s at -O2; a torch one 26.1 s against 30.1 s). Not -O0: GCC then refuses the
# torch PCH, which is built at -O2 ("__OPTIMIZE__ not defined"), and parses torch's headers
# again. -DVLA_TESTS_OG=OFF compiles the tests like the library.
option(VLA_TESTS_OG "Compile the test suites at -Og (faster builds)" ON)
if(VLA_TESTS_OG)
  add_compile_options(-Og)
endif()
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
