# vla_data: dataset formats only — episode datasets (HDF5, robomimic-like), frame datasets and
# scene QA sets (CSV + PNG, seed 001). The recorders that fill them live in vla_collect.
find_package(HDF5 REQUIRED COMPONENTS C CXX)
file(GLOB data_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vla_data STATIC ${data_sources})
target_include_directories(vla_data PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(vla_data PUBLIC vla_core vla_sim PRIVATE ${HDF5_C_LIBRARIES} vla_warnings)
