# One precompiled header of <torch/torch.h>, built once and reused by every target that
# includes torch (vla_use_torch_pch). Building it takes about a minute on 2 cores; without it
# every torch translation unit pays that cost again.
add_library(vla_torch_pch OBJECT ${CMAKE_CURRENT_LIST_DIR}/torch_pch.cpp)
target_link_libraries(vla_torch_pch PRIVATE vla_torch vla_warnings)
target_precompile_headers(vla_torch_pch PRIVATE <torch/torch.h>)

# _vla_reaches_torch(FILE OUT): sets OUT to TRUE when FILE includes libtorch, directly or through
# the project's own headers. The answer for each header is memoized in a global property, so a
# configure scans every project file once.
function(_vla_reaches_torch file out)
  get_property(known GLOBAL PROPERTY "_vla_torch_scan:${file}" SET)
  if(known)
    get_property(answer GLOBAL PROPERTY "_vla_torch_scan:${file}")
    set(${out} ${answer} PARENT_SCOPE)
    return()
  endif()
  # Mark first: an include cycle then ends instead of recursing forever.
  set_property(GLOBAL PROPERTY "_vla_torch_scan:${file}" FALSE)
  set(answer FALSE)
  file(STRINGS ${file} includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  get_filename_component(dir ${file} DIRECTORY)
  foreach(line IN LISTS includes)
    if(line MATCHES "<(torch|ATen|c10)/")
      set(answer TRUE)
      break()
    endif()
    if(NOT line MATCHES "\"([^\"]+)\"")
      continue()
    endif()
    set(name ${CMAKE_MATCH_1})
    # The include roots targets use: src/, the project root, bench/ ("harness/…"), tests/.
    foreach(base IN ITEMS ${dir} ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}
                          ${PROJECT_SOURCE_DIR}/bench ${PROJECT_SOURCE_DIR}/tests)
      if(EXISTS ${base}/${name})
        get_filename_component(header ${base}/${name} ABSOLUTE)
        _vla_reaches_torch(${header} child)
        if(child)
          set(answer TRUE)
        endif()
        break()
      endif()
    endforeach()
    if(answer)
      break()
    endif()
  endforeach()
  set_property(GLOBAL PROPERTY "_vla_torch_scan:${file}" ${answer})
  set(${out} ${answer} PARENT_SCOPE)
endfunction()

# vla_use_torch_pch(TARGET): the torch PCH for the target's sources that include torch. Sources
# that do not are compiled without it: force-including the 780 MB header costs a torch-free
# file ~12 s instead of ~1 s and puts megabytes of torch debug info into its object.
#
# With VLA_UNITY (cmake/unity.cmake) the target's torch sources are compiled in unity groups of
# VLA_UNITY_TORCH_BATCH files and its torch-free ones in groups of VLA_UNITY_BATCH: most of a
# torch file's compile time is loading the PCH (5.5 s for an empty file here) and instantiating
# the same torch templates, which a group pays once.
function(vla_use_torch_pch target)
  target_precompile_headers(${target} REUSE_FROM vla_torch_pch)
  get_target_property(sources ${target} SOURCES)
  get_target_property(source_dir ${target} SOURCE_DIR)
  set(torch_sources)
  set(plain_sources)
  foreach(source IN LISTS sources)
    if(NOT source MATCHES "\\.(cpp|cc|cxx)$")
      continue()
    endif()
    get_filename_component(path ${source} ABSOLUTE BASE_DIR ${source_dir})
    _vla_reaches_torch(${path} uses_torch)
    if(uses_torch)
      list(APPEND torch_sources ${path})
    else()
      list(APPEND plain_sources ${path})
      set_source_files_properties(${path} TARGET_DIRECTORY ${target}
                                  PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
    endif()
  endforeach()
  if(NOT VLA_UNITY)
    return()
  endif()
  # A group may not mix PCH and non-PCH sources, so the target switches to explicit groups.
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  _vla_unity_groups(${target} torch ${VLA_UNITY_TORCH_BATCH} ${torch_sources})
  _vla_unity_groups(${target} plain ${VLA_UNITY_BATCH} ${plain_sources})
endfunction()
