# vla_core: torch-free foundations (errors, files, config, images, safetensors bytes, logging).
# vla_core_torch: the bridges to torch::Tensor, kept in *_torch.{h,cpp} so that the widely
# included core headers never pull in <torch/torch.h>.
file(GLOB core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB core_torch_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_torch.cpp)
list(REMOVE_ITEM core_sources ${core_torch_sources})

add_library(vla_core STATIC ${core_sources})
target_include_directories(vla_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_include_directories(vla_core PRIVATE ${TURBOJPEG_INCLUDE_DIR})
target_link_libraries(vla_core
  PUBLIC nlohmann_json::nlohmann_json yaml-cpp spdlog::spdlog Threads::Threads
  PRIVATE PNG::PNG ${TURBOJPEG_LIBRARY} vla_warnings)
target_compile_definitions(vla_core PUBLIC VLA_VERSION="${PROJECT_VERSION}")

add_library(vla_core_torch STATIC ${core_torch_sources})
target_link_libraries(vla_core_torch PUBLIC vla_core vla_torch PRIVATE vla_warnings)
vla_use_torch_pch(vla_core_torch)
