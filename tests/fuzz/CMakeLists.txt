# libFuzzer targets, built only with -DVLA_FUZZ=ON and clang (the top-level CMakeLists returns
# before torch is found). Each target compiles the torch-free sources it exercises directly, so
# that every line of them is instrumented by the sanitizers.
#
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DVLA_FUZZ=ON
#   ninja -C build-fuzz safetensors_fuzz
#   build-fuzz/tests/fuzz/safetensors_fuzz -max_total_time=60 build-fuzz/tests/fuzz/corpus tests/fuzz/corpus
#
# The first directory receives the inputs libFuzzer finds (the committed seeds stay untouched);
# the seeds and the dictionary are described in docs/safetensors.md.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VLA_FUZZ=ON needs clang (libFuzzer): "
                      "CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DVLA_FUZZ=ON")
endif()

find_package(nlohmann_json 3 REQUIRED)

set(VLA_FUZZ_SANITIZERS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

add_executable(safetensors_fuzz
  safetensors_fuzz.cpp
  ${PROJECT_SOURCE_DIR}/src/vla/core/safetensors.cpp
  ${PROJECT_SOURCE_DIR}/src/vla/core/error.cpp
  ${PROJECT_SOURCE_DIR}/src/vla/core/file_io.cpp
  ${PROJECT_SOURCE_DIR}/src/vla/core/os_error.cpp)
target_include_directories(safetensors_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(safetensors_fuzz PRIVATE ${VLA_FUZZ_SANITIZERS} -fno-omit-frame-pointer)
target_link_options(safetensors_fuzz PRIVATE ${VLA_FUZZ_SANITIZERS})
target_link_libraries(safetensors_fuzz PRIVATE nlohmann_json::nlohmann_json vla_warnings)

# libFuzzer writes what it finds into the first corpus directory; this one is writable and
# outside the source tree.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus)
