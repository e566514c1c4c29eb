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

file(GLOB text_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vla_text STATIC ${text_sources})
target_link_libraries(vla_text
  PUBLIC vla_core
  PRIVATE PkgConfig::VLA_PCRE2 PkgConfig::VLA_UTF8PROC PkgConfig::VLA_SENTENCEPIECE ZLIB::ZLIB
          vla_warnings)
