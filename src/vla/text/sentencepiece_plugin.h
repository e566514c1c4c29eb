// The C interface of the SentencePiece plugin (libvla_sentencepiece.so).
//
// Why a plugin: Debian's libsentencepiece carries its own copy of protobuf 3.14, while libtorch
// pulls in the system's libprotobuf 3.21. Linked into one process, the two copies interpose and
// the process dies at start-up ("compiled against version 3.14.0 ... installed version 3.21.12").
// So libsentencepiece is linked only into this small plugin, which vla_text loads on first use
// with dlopen(RTLD_LOCAL | RTLD_DEEPBIND): the plugin and the library it needs then bind to their
// own protobuf symbols first, and the rest of the process never sees them.
//
// Buffers returned by the plugin are malloc'd and released with vla_spm_free_buffer.
#pragma once

#include <stddef.h>

extern "C" {

struct vla_spm;

enum vla_spm_piece_kind {
  VLA_SPM_NORMAL = 0,
  VLA_SPM_CONTROL = 1,
  VLA_SPM_UNKNOWN = 2,
  VLA_SPM_BYTE = 4,
};

// A model from a serialized ModelProto, or null with a message in *error (free it).
vla_spm* vla_spm_load(const char* data, size_t size, char** error);
void vla_spm_free(vla_spm* model);
int vla_spm_piece_size(const vla_spm* model);
// The piece as the model spells it ("▁the", "<s>", "<0x41>"); *size receives its length.
char* vla_spm_id_to_piece(const vla_spm* model, int id, size_t* size);
int vla_spm_piece_kind(const vla_spm* model, int id);  // vla_spm_piece_kind bits
// 0 on success: *ids (count *count) or *error.
int vla_spm_encode(const vla_spm* model, const char* text, size_t size, int** ids, size_t* count,
                   char** error);
int vla_spm_decode(const vla_spm* model, const int* ids, size_t count, char** text, size_t* size,
                   char** error);
void vla_spm_free_buffer(void* buffer);

}  // extern "C"
