// The plugin side of sentencepiece_plugin.h: thin C wrappers over SentencePieceProcessor.
// Built as its own shared module (see CMakeLists.txt); never linked into vla_text directly.
#include "vla/text/sentencepiece_plugin.h"

#include <sentencepiece_processor.h>

#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

struct vla_spm {
  sentencepiece::SentencePieceProcessor processor;
};

namespace {

char* copy_out(const std::string& text, size_t* size = nullptr) {
  auto* out = static_cast<char*>(std::malloc(text.size() + 1));
  if (out == nullptr) return nullptr;
  std::memcpy(out, text.data(), text.size());
  out[text.size()] = '\0';
  if (size) *size = text.size();
  return out;
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) vla_spm* vla_spm_load(const char* data, size_t size,
                                                             char** error) {
  auto* model = new (std::nothrow) vla_spm;
  if (model == nullptr) {
    *error = copy_out("out of memory");
    return nullptr;
  }
  const auto status = model->processor.LoadFromSerializedProto(absl::string_view(data, size));
  if (!status.ok()) {
    *error = copy_out(status.ToString());
    delete model;
    return nullptr;
  }
  return model;
}

__attribute__((visibility("default"))) void vla_spm_free(vla_spm* model) {
  delete model;
}

__attribute__((visibility("default"))) int vla_spm_piece_size(const vla_spm* model) {
  return model->processor.GetPieceSize();
}

__attribute__((visibility("default"))) char* vla_spm_id_to_piece(const vla_spm* model, int id,
                                                                 size_t* size) {
  return copy_out(model->processor.IdToPiece(id), size);
}

__attribute__((visibility("default"))) int vla_spm_piece_kind(const vla_spm* model, int id) {
  const auto& sp = model->processor;
  return (sp.IsControl(id) ? VLA_SPM_CONTROL : 0) | (sp.IsUnknown(id) ? VLA_SPM_UNKNOWN : 0) |
         (sp.IsByte(id) ? VLA_SPM_BYTE : 0);
}

__attribute__((visibility("default"))) int vla_spm_encode(const vla_spm* model, const char* text,
                                                          size_t size, int** ids, size_t* count,
                                                          char** error) {
  std::vector<int> out;
  const auto status = model->processor.Encode(absl::string_view(text, size), &out);
  if (!status.ok()) {
    *error = copy_out(status.ToString());
    return 1;
  }
  *count = out.size();
  *ids = static_cast<int*>(std::malloc(sizeof(int) * (out.size() + 1)));
  if (*ids == nullptr) return 1;
  std::memcpy(*ids, out.data(), sizeof(int) * out.size());
  return 0;
}

__attribute__((visibility("default"))) int vla_spm_decode(const vla_spm* model, const int* ids,
                                                          size_t count, char** text, size_t* size,
                                                          char** error) {
  std::string out;
  const auto status = model->processor.Decode(std::vector<int>(ids, ids + count), &out);
  if (!status.ok()) {
    *error = copy_out(status.ToString());
    return 1;
  }
  *text = copy_out(out, size);
  return *text == nullptr ? 1 : 0;
}

__attribute__((visibility("default"))) void vla_spm_free_buffer(void* buffer) {
  std::free(buffer);
}

}  // extern "C"
