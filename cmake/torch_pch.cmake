# One precompiled header of <torch/torch.h>, built once and reused by every target that
# includes torch (vla_use_torch_pch). Building it takes about a minute on 2 cores; without it
# every torch translation unit pays that cost again.
add_library(vla_torch_pch OBJECT ${CMAKE_CURRENT_LIST_DIR}/torch_pch.cpp)
target_link_libraries(vla_torch_pch PRIVATE vla_torch vla_warnings)
target_precompile_headers(vla_torch_pch PRIVATE <torch/torch.h>)

function(vla_use_torch_pch target)
  target_precompile_headers(${target} REUSE_FROM vla_torch_pch)
endfunction()
