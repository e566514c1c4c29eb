# vla_train: the Trainer (stages, freeze sets, LoRA stages), AdamW and schedules, background batch
# loading with augmentation, checkpoints with resumable trainer state, metrics.jsonl and plots.
# rl/: the PPO trainer over sim::RlTask (docs/rl.md).
file(GLOB train_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/rl/*.cpp)
add_library(vla_train STATIC ${train_sources})
target_link_libraries(vla_train PUBLIC vla_policy vla_data vla_audio vla_text vla_core_torch PRIVATE vla_warnings)
vla_use_torch_pch(vla_train)
