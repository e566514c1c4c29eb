# Runs the real `vla` binary as a user would and checks exit codes and messages.
vla_add_test(cli_tests MODULE cli SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cpp LIBS vla_core)
target_compile_definitions(cli_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
add_dependencies(cli_tests vla)
