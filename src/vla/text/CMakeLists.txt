# vla_text: tokenizers (byte-level BPE from tokenizer.json, SentencePiece, the BPE trainer).
# Torch-free. Outside libraries, all Debian packages installed by scripts/setup:
#   libpcre2-dev (Unicode regexes of pre-tokenizers), libutf8proc-dev (NFC and friends),
#   libsentencepiece-dev (SentencePiece models), zlib1g-dev (gzip-compressed tokenizer.json).
find_package(PkgConfig REQUIRED)
pkg_check_modules(VLA_PCRE2 REQUIRED IMPORTED_TARGET libpcre2-8)
pkg_check_modules(VLA_UTF8PROC REQUIRED IMPORTED_TARGET libutf8proc)
# GLOBAL: tests/text links the same target for the library's trainer.
pkg_check_modules(VLA_SENTENCEPIECE REQUIRED IMPORTED_TARGET GLOBAL sentencepiece)
find_package(ZLIB REQUIRED)

# libsentencepiece bundles protobuf 3.14, which clashes with the protobuf libtorch loads; it is
# linked only into a plugin that vla_text dlopens with RTLD_DEEPBIND (sentencepiece_plugin.h).
add_library(vla_sentencepiece MODULE ${CMAKE_CURRENT_SOURCE_DIR}/sentencepiece_plugin.cpp)
target_include_directories(vla_sentencepiece PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(vla_sentencepiece PRIVATE PkgConfig::VLA_SENTENCEPIECE vla_warnings)
set_target_properties(vla_sentencepiece PROPERTIES PREFIX "lib"
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin CXX_VISIBILITY_PRESET hidden)

file(GLOB text_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM text_sources ${CMAKE_CURRENT_SOURCE_DIR}/sentencepiece_plugin.cpp)
add_library(vla_text STATIC ${text_sources})
target_link_libraries(vla_text
  PUBLIC vla_core ${CMAKE_DL_LIBS}
  PRIVATE PkgConfig::VLA_PCRE2 PkgConfig::VLA_UTF8PROC ZLIB::ZLIB vla_warnings)
target_compile_definitions(vla_text PRIVATE
  VLA_SENTENCEPIECE_PLUGIN_PATH="$<TARGET_FILE:vla_sentencepiece>")
add_dependencies(vla_text vla_sentencepiece)
