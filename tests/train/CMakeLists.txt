# Trainer suites (label train): config binding and errors, split, schedules, patterns, the batch
# loader, short end-to-end runs on tiny datasets recorded in the test, and the shipped recipes
# and experiment chains (configs/, scripts/reproduce --dry-run).
file(GLOB train_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
vla_add_test(train_tests MODULE train TORCH SOURCES ${train_tests} LIBS vla_train vla_collect)
