# vla_eval: offline metrics (seed-001 protocol: majority vote, pose simulation, Riemannian
# distance), closed-loop rollouts in the nav world, and the report (Markdown, HTML, JSON).
file(GLOB eval_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vla_eval STATIC ${eval_sources})
# vla_runtime: the closed loop can blend chunks with the runtime's own ChunkScheduler, so an
# evaluation executes a policy the way `vla serve` does.
target_link_libraries(vla_eval PUBLIC vla_policy vla_sim vla_data vla_runtime PRIVATE vla_warnings)
vla_use_torch_pch(vla_eval)
# The bell detector baseline (cue_baselines.h) when the audio module is configured.
if(TARGET vla_audio)
  target_link_libraries(vla_eval PUBLIC vla_audio)
  target_compile_definitions(vla_eval PRIVATE VLA_EVAL_HAS_AUDIO=1)
endif()
