# text_tests: the tokenizers. The SentencePiece test trains models at test time through the
# library's trainer (libsentencepiece_train), so the suite links it directly.
file(GLOB text_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(REMOVE_ITEM text_test_sources ${CMAKE_CURRENT_SOURCE_DIR}/sentencepiece_torch_test.cpp)
vla_add_test(text_tests MODULE text SOURCES ${text_test_sources} LIBS vla_text)
target_link_libraries(text_tests PRIVATE PkgConfig::VLA_SENTENCEPIECE nlohmann_json::nlohmann_json)

# The same tokenizer inside a process that also loads libtorch (see sentencepiece_plugin.h).
vla_add_test(text_torch_tests MODULE text TORCH
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sentencepiece_torch_test.cpp LIBS vla_text)
