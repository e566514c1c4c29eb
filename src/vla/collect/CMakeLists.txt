# vla_collect: every recorder that fills a dataset from a world — expert episodes (HDF5), the
# seed-001 frame set and scene QA (CSV + PNG), DAgger episodes and frames driven by a policy —
# with the resumable loop and the settings check they share. Formats live in vla_data.
file(GLOB collect_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vla_collect STATIC ${collect_sources})
target_link_libraries(vla_collect PUBLIC vla_data vla_sim vla_policy PRIVATE vla_warnings)
vla_use_torch_pch(vla_collect)
