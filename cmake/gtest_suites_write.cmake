# Script mode (cmake -P), run after TARGET links: lists BINARY's GoogleTest cases and writes OUT,
# a CTest file with one test per suite (see gtest_suites.cmake). A suite whose every case is
# DISABLED_ is registered disabled, so ctest counts it as gtest_discover_tests did.
execute_process(
  COMMAND ${BINARY} --gtest_list_tests
  WORKING_DIRECTORY ${WORKING_DIRECTORY}
  OUTPUT_VARIABLE listing
  RESULT_VARIABLE status
  TIMEOUT 60)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${BINARY} --gtest_list_tests failed (${status}):\n${listing}")
endif()

string(REPLACE ";" "\\;" listing "${listing}")
string(REPLACE "\n" ";" lines "${listing}")
set(suites)
set(suite "")
foreach(line IN LISTS lines)
  # Strip GoogleTest's "  # GetParam() = ..." / "  # TypeParam = ..." annotations.
  string(REGEX REPLACE "[ ]*#.*$" "" line "${line}")
  if(line STREQUAL "")
    continue()
  endif()
  if(line MATCHES "^([^ ].*)\\.$")
    set(suite ${CMAKE_MATCH_1})
    list(APPEND suites ${suite})
    set(enabled_${suite} FALSE)
  elseif(line MATCHES "^  (.+)$" AND NOT suite STREQUAL "")
    if(NOT CMAKE_MATCH_1 MATCHES "^DISABLED_" AND NOT suite MATCHES "(^|/)DISABLED_")
      set(enabled_${suite} TRUE)
    endif()
  endif()
endforeach()

set(content "")
foreach(suite IN LISTS suites)
  set(name "${TARGET}/${suite}")
  string(APPEND content
         "add_test([==[${name}]==] [==[${BINARY}]==] [==[--gtest_filter=${suite}.*]==])\n"
         "set_tests_properties([==[${name}]==] PROPERTIES LABELS [==[${LABEL}]==]"
         " WORKING_DIRECTORY [==[${WORKING_DIRECTORY}]==]")
  if(NOT enabled_${suite})
    string(APPEND content " DISABLED TRUE")
  endif()
  string(APPEND content ")\n")
endforeach()
file(WRITE ${OUT} "${content}")
