# Data safety suites (label data): every writer under an injected write failure (a full disk:
# vla/core/write_fault.h) keeps what it completed and resumes once space is back, and a resumed
# recording refuses other settings. The rest of this folder holds committed test fixtures.
vla_add_test(data_tests MODULE data SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/write_fault_test.cpp
             ${CMAKE_CURRENT_SOURCE_DIR}/recording_settings_test.cpp LIBS vla_data vla_runtime)
vla_add_test(data_torch_tests MODULE data TORCH
             SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_write_fault_torch_test.cpp
             LIBS vla_train)
# `vla record` run as a user would (disk full on a 1 MB tmpfs where mounting is allowed, other
# settings, another user's folder); kept here rather than in tests/cli to read the datasets back.
vla_add_test(data_record_cli_tests MODULE data
             SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/record_cli_test.cpp LIBS vla_data)
target_compile_definitions(data_record_cli_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
add_dependencies(data_record_cli_tests vla)
