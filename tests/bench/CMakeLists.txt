# Benchmark correctness (never speed): C++ vs PyTorch-reference parity, the hot-loop
# allocation count and fused-vs-eager training parity (bench_tests), and `vla bench --quick` writing valid JSON (bench_cli_tests).
vla_add_test(bench_tests MODULE bench TORCH
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/reference_parity_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/hot_loop_alloc_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/fused_training_parity_test.cpp
  LIBS vla_bench_harness vla_policy vla_text)

vla_add_test(bench_cli_tests MODULE bench TORCH
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench_cli_test.cpp LIBS vla_bench_harness)
target_compile_definitions(bench_cli_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
add_dependencies(bench_cli_tests vla)
