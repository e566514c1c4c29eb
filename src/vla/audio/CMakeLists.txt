# vla_audio: WAV I/O, log-mel features, procedural sounds (bells, distractors, room noise), the
# microphone stream and the bell task. Torch-free, no outside libraries beyond core.
file(GLOB audio_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vla_audio STATIC ${audio_sources})
target_link_libraries(vla_audio PUBLIC vla_core PRIVATE vla_warnings)
