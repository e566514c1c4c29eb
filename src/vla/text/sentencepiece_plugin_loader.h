// Loads libvla_sentencepiece.so once per process (see sentencepiece_plugin.h for why it is a
// plugin) and hands out its functions. The path comes from $VLA_SENTENCEPIECE_PLUGIN, else the
// build tree's copy, else the directory of the running executable.
#pragma once

#include "vla/text/sentencepiece_plugin.h"

namespace vla::text {

struct SentencePiecePlugin {
  decltype(&vla_spm_load) load;
  decltype(&vla_spm_free) free;
  decltype(&vla_spm_piece_size) piece_size;
  decltype(&vla_spm_id_to_piece) id_to_piece;
  decltype(&vla_spm_piece_kind) piece_kind;
  decltype(&vla_spm_encode) encode;
  decltype(&vla_spm_decode) decode;
  decltype(&vla_spm_free_buffer) free_buffer;
};

// Throws vla::Error (kUnsupported) naming every path tried when the plugin cannot be loaded.
const SentencePiecePlugin& sentencepiece_plugin();

}  // namespace vla::text
