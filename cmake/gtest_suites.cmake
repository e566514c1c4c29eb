# vla_register_gtest_suites(TARGET LABEL): registers each GoogleTest suite of TARGET as one CTest
# test, `<target>/<Suite>`, run as `TARGET --gtest_filter=<Suite>.*` in the target's build
# folder.
#
# Why suites and not single cases (gtest_discover_tests): a binary that links libtorch spends
# about 0.55 s starting (torch's operator registration), measured on every torch test binary
# here, and a process per case paid it ~600 times per `make test` (measured: the whole ctest
# run took 439 s instead of 578 s). A failing case is still named: ctest --output-on-failure
# prints the GoogleTest report.
#
# The list is read from the built binary after each link (cmake/gtest_suites_write.cmake), as
# gtest_discover_tests does; until the binary exists, CTest shows one failing placeholder.
set(_VLA_GTEST_SUITES_WRITER ${CMAKE_CURRENT_LIST_DIR}/gtest_suites_write.cmake)

function(vla_register_gtest_suites target label)
  set(suites_file ${CMAKE_CURRENT_BINARY_DIR}/${target}_suites.cmake)
  set(include_file ${CMAKE_CURRENT_BINARY_DIR}/${target}_suites_include.cmake)
  add_custom_command(
    TARGET ${target} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -D BINARY=$<TARGET_FILE:${target}> -D TARGET=${target}
            -D LABEL=${label} -D WORKING_DIRECTORY=${CMAKE_CURRENT_BINARY_DIR}
            -D OUT=${suites_file} -P ${_VLA_GTEST_SUITES_WRITER}
    BYPRODUCTS ${suites_file}
    VERBATIM)
  file(WRITE ${include_file}
       "if(EXISTS \"${suites_file}\")\n"
       "  include(\"${suites_file}\")\n"
       "else()\n"
       "  add_test(\"${target}_NOT_BUILT\" \"${target}_NOT_BUILT\")\n"
       "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${include_file})
endfunction()
