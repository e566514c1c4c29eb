# Formatting is checked like any other test (label lint).
add_test(NAME lint.clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/lint)
set_tests_properties(lint.clang_format PROPERTIES LABELS lint)
