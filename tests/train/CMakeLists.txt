# Trainer suites (label train): config binding and errors, split, schedules, patterns, the batch
# loader, short end-to-end runs on tiny datasets recorded in the test, and the shipped recipes
# and experiment chains (configs/, scripts/reproduce --dry-run).
file(GLOB train_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER train_tests EXCLUDE REGEX "distributed_torch_test\\.cpp$")
vla_add_test(train_tests MODULE train TORCH SOURCES ${train_tests} LIBS vla_train vla_collect)

# Data-parallel training through the real binary (`vla train --nproc`, torchrun's variables).
vla_add_test(train_distributed_tests MODULE train TORCH
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/distributed_torch_test.cpp LIBS vla_train vla_collect)
target_compile_definitions(train_distributed_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
add_dependencies(train_distributed_tests vla)
