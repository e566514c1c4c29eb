cmake_minimum_required(VERSION 3.25)
# C is enabled because find_package(HDF5 COMPONENTS C CXX) and MuJoCo's config need it.
project(libvla VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# CMAKE_POSITION_INDEPENDENT_CODE stays unset on purpose: g++ on Debian defaults to PIE, so
# static libraries, executables and the torch precompiled header (an object library) all compile
# alike and the PCH is accepted everywhere; with it ON, gcc rejects the PCH ("different -fpie").
# Shared modules (plugins) still get -fPIC, CMake's default for them.
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(VLA_FUZZ "Build only the libFuzzer targets (needs clang)" OFF)
option(VLA_CLANG_TIDY "Run clang-tidy on every project source while building" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/warnings.cmake)

if(VLA_FUZZ)
  # The fuzz build compiles only the torch-free parts it exercises, with sanitizers.
  add_subdirectory(tests/fuzz)
  return()
endif()

if(VLA_CLANG_TIDY)
  find_program(CLANG_TIDY_PROGRAM clang-tidy REQUIRED)
  set(CMAKE_CXX_CLANG_TIDY ${CLANG_TIDY_PROGRAM})
endif()

include(cmake/dependencies.cmake)
include(cmake/unity.cmake)
include(cmake/torch_pch.cmake)

enable_testing()
find_package(GTest REQUIRED)
include(cmake/vla_test.cmake)

# Modules in dependency order (see DESIGN.md): each one only links the ones above it.
# A module folder joins the build once it has a CMakeLists.txt.
set(VLA_MODULES core text audio nn policy sim data collect train eval runtime serve ros2 CACHE
    STRING "Modules to build (a subset speeds up work on one module)")
# A build tree configured before collect existed keeps the old list in its cache.
if(NOT "collect" IN_LIST VLA_MODULES AND "data" IN_LIST VLA_MODULES AND "policy" IN_LIST VLA_MODULES)
  list(APPEND VLA_MODULES collect)
endif()
foreach(module IN LISTS VLA_MODULES)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/vla/${module}/CMakeLists.txt)
    add_subdirectory(src/vla/${module})
  endif()
endforeach()
add_subdirectory(apps/vla)
add_subdirectory(tests)
add_subdirectory(bench)
