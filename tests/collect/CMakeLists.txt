# Recorder suites (label collect): expert episodes (nav, tabletop), the frame set, scene QA and
# the resumed-settings check in collect_tests; the policy-driven DAgger recorders in
# collect_torch_tests; `vla record` run as a user would (disk full on a 1 MB tmpfs where mounting
# is allowed, other settings, another user's folder) in collect_record_cli_tests.
file(GLOB collect_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB collect_torch_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_torch_test.cpp)
list(REMOVE_ITEM collect_tests ${collect_torch_tests}
     ${CMAKE_CURRENT_SOURCE_DIR}/record_cli_test.cpp)
vla_add_test(collect_tests MODULE collect SOURCES ${collect_tests} LIBS vla_collect)
vla_add_test(collect_torch_tests MODULE collect TORCH SOURCES ${collect_torch_tests}
             LIBS vla_collect vla_text vla_test_support_torch)
vla_add_test(collect_record_cli_tests MODULE collect
             SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/record_cli_test.cpp LIBS vla_data)
target_compile_definitions(collect_record_cli_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
add_dependencies(collect_record_cli_tests vla)
