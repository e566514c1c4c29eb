# Runs the real `vla` binary as a user would and checks exit codes and messages.
vla_add_test(cli_tests MODULE cli SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cpp LIBS vla_core)
target_compile_definitions(cli_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
add_dependencies(cli_tests vla)

# Broken copies of models/nav_demo through `vla eval` (the checkpoint checks of Policy::load).
vla_add_test(cli_checkpoint_tests MODULE cli
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_cli_test.cpp LIBS vla_core)
target_compile_definitions(cli_checkpoint_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>"
  VLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_checkpoint_tests vla)

vla_add_test(cli_sim_tests MODULE cli SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sim_cli_test.cpp)
target_compile_definitions(cli_sim_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
add_dependencies(cli_sim_tests vla)

# `vla eval --workers` and hand-started ranks against the serial report.
vla_add_test(cli_eval_workers_tests MODULE cli
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/eval_workers_cli_test.cpp)
target_compile_definitions(cli_eval_workers_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
add_dependencies(cli_eval_workers_tests vla)

# `vla eval --suite instruct` with the scripted expert (the benchmark suite's one command).
vla_add_test(cli_eval_suite_tests MODULE cli
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/eval_suite_cli_test.cpp)
target_compile_definitions(cli_eval_suite_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
add_dependencies(cli_eval_suite_tests vla)

# The tabletop scene QA set (`vla record --qa --held-out`) scored by `vla eval --qa` with a tiny
# tabletop-shaped checkpoint written in-process (hence TORCH).
if(TARGET vla_test_support_torch)
  vla_add_test(cli_scene_qa_tests MODULE cli TORCH
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/scene_qa_cli_test.cpp
    LIBS vla_data vla_sim vla_test_support_torch)
  target_compile_definitions(cli_scene_qa_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
  add_dependencies(cli_scene_qa_tests vla)
endif()

# `vla sounds`: the sound corpus (WAV + clips.jsonl) and its espeak-ng speech bank.
vla_add_test(cli_sounds_tests MODULE cli SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sounds_cli_test.cpp)
target_compile_definitions(cli_sounds_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
add_dependencies(cli_sounds_tests vla)

# `vla audio pretrain|align`: recipe resolution and the errors before training.
vla_add_test(cli_audio_tests MODULE cli SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/audio_cli_test.cpp)
target_compile_definitions(cli_audio_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>"
  VLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_audio_tests vla)

# `vla quantize`: published-layout checkpoints to int8 / bf16, and its refusals.
vla_add_test(cli_quantize_tests MODULE cli
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/quantize_cli_test.cpp LIBS vla_core)
target_compile_definitions(cli_quantize_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>"
  VLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_quantize_tests vla)

# SmolVLA / Qwen2-VL checkpoints written in-process (hence TORCH) through `vla eval` and
# `vla serve` (docs/families.md, "Serving and evaluating a family checkpoint").
if(TARGET vla_test_support_torch)
  vla_add_test(cli_family_tests MODULE cli TORCH
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/family_cli_test.cpp
    LIBS vla_sim vla_test_support_torch)
  target_compile_definitions(cli_family_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>")
  add_dependencies(cli_family_tests vla)
endif()

# `vla train` on an RL recipe (configs/loco_lmo.yaml): a tiny PPO run of the loco controller.
vla_add_test(cli_rl_tests MODULE cli SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rl_cli_test.cpp)
target_compile_definitions(cli_rl_tests PRIVATE VLA_BINARY="$<TARGET_FILE:vla>"
  VLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_rl_tests vla)
