# Formatting is checked like any other test (label lint).
add_test(NAME lint.clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/lint)
set_tests_properties(lint.clang_format PROPERTIES LABELS lint)
# Worlds are plugins: only a world's folder and the registry include its headers (label lint).
add_test(NAME lint.world_includes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/world_includes.sh
                                          ${PROJECT_SOURCE_DIR})
set_tests_properties(lint.world_includes PROPERTIES LABELS lint)
# Functions stay readable: none in src/ or apps/ over 150 lines without a '// Long:' reason above it.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME lint.long_functions COMMAND ${Python3_EXECUTABLE}
                                          ${CMAKE_CURRENT_SOURCE_DIR}/long_functions.py
                                          ${PROJECT_SOURCE_DIR})
set_tests_properties(lint.long_functions PROPERTIES LABELS lint)
