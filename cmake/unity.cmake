# Unity builds (the Makefile, hence `make test` and CI, turns VLA_UNITY on; plain `cmake` leaves
# it off, where an edit would recompile a whole group). Every target's sources are compiled a few
# files per translation unit, which pays the shared headers (the standard library, GoogleTest,
# nlohmann/json, Boost.Beast, the torch PCH) once per group instead of once per file.
#
# Measured on this machine: two policy test files took 108 s + 131 s alone and 136 s as one
# unity file (torch groups); see docs/architecture.md for the whole-build figures.
#
# A group is one translation unit, so file-local names (`namespace { … }`, `static`) must not
# collide within a target. Generated sources (Fast-DDS types, embedded web assets) are grouped
# too; they compile together as they are.
option(VLA_UNITY "compile every target's sources in unity groups" OFF)
set(VLA_UNITY_BATCH 8 CACHE STRING "torch-free sources per unity group (VLA_UNITY)")
set(VLA_UNITY_TORCH_BATCH 6 CACHE STRING "torch sources per unity group (VLA_UNITY)")

if(VLA_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE ${VLA_UNITY_BATCH})
endif()

# _vla_unity_groups(TARGET PREFIX BATCH SOURCES...): puts SOURCES into UNITY_GROUPs
# PREFIX_0, PREFIX_1, ... of at most BATCH files (a lone file compiles on its own).
function(_vla_unity_groups target prefix batch)
  set(index 0)
  foreach(path IN LISTS ARGN)
    math(EXPR group "${index} / ${batch}")
    set_source_files_properties(${path} TARGET_DIRECTORY ${target}
                                PROPERTIES UNITY_GROUP "${prefix}_${group}")
    math(EXPR index "${index} + 1")
  endforeach()
endfunction()
