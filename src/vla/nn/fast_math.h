// Vectorized float math for the inference kernels (decoder_kernel.h, vit_kernel.h): exp, row
// softmax, SiLU(gate)·up, GELU (tanh form), LayerNorm and RMSNorm rows. Torch-free.
//
// Why: the project compiles for baseline x86-64 (SSE2), where the kernels' `std::exp` is a
// scalar libm call per element — ~90k of them per backbone prefill, more time than the matrix
// products. These loops are written so the compiler vectorizes them (branch-free exp, reductions
// over a fixed number of independent lanes) and fast_math.cpp compiles each of them for AVX-512,
// AVX2+FMA and the baseline SSE2 (vectors of 16, 8 and 4 floats), and picks one table of them
// once, for the CPU it runs on: no project-wide flag changes.
//
// Contract:
// - exp: within 2 ulp of std::exp for x in [-87.3, 88.7] (relative error < 3e-7); x below
//   -87.34 (including the -1e30 of masked attention scores) gives 0, x above 88.73 gives +inf,
//   NaN stays NaN. (Results that would be denormal, x in [-103.9, -87.34], are flushed to 0.)
// - The row reductions (softmax sum, norm means) sum in a fixed order (16 lanes) that does not
//   depend on the instruction set, so every table gives the same result up to FMA contraction.
// - Outputs may alias inputs exactly (same pointer), never partially.
#pragma once

#include <cstdint>
#include <string_view>

namespace vla::nn::fast {

// The loops compiled for one instruction set. The free functions below call kernels(): the best
// table this CPU runs; tests call each table through kernels_for().
struct Kernels {
  const char* isa;  // "avx512f", "avx2" or "baseline"
  void (*exp)(const float* x, std::int64_t n, float* out);
  void (*softmax_row)(float* row, std::int64_t n);
  void (*silu_mul)(const float* gate, const float* up, std::int64_t n, float* out);
  void (*gelu_tanh)(float* x, std::int64_t n);
  void (*layer_norm_rows)(const float* x, std::int64_t rows, std::int64_t dim, const float* weight,
                          const float* bias, float eps, float* out);
  void (*rms_norm_rows)(const float* x, std::int64_t rows, std::int64_t dim, const float* weight,
                        float eps, float* out);
};
const Kernels& kernels();
// The table for `isa`, or nullptr when this build has none for it or this CPU cannot run it.
const Kernels* kernels_for(std::string_view isa);

// One value; the same function as the loops use (through a one-element loop: not for hot code).
float exp(float x);

// out[i] = exp(x[i]) for n values.
void exp(const float* x, std::int64_t n, float* out);

// In place: row = softmax(row) over n values (max-subtracted, so huge negatives such as the
// -1e30 of masked scores get 0 weight; a row that is all -1e30 becomes uniform, as torch does).
void softmax_row(float* row, std::int64_t n);

// out[i] = gate[i] · sigmoid(gate[i]) · up[i] (Llama's SwiGLU) for n values.
void silu_mul(const float* gate, const float* up, std::int64_t n, float* out);

// In place: x = 0.5·x·(1 + tanh(√(2/π)·(x + 0.044715·x³))), torch::gelu(x, "tanh").
void gelu_tanh(float* x, std::int64_t n);

// out[r] = (x[r] - mean) / sqrt(var + eps) · weight + bias for `rows` rows of `dim` values
// (biased variance, as torch::layer_norm). weight/bias may be nullptr (1 / 0).
void layer_norm_rows(const float* x, std::int64_t rows, std::int64_t dim, const float* weight,
                     const float* bias, float eps, float* out);

// out[r] = x[r] / sqrt(mean(x[r]²) + eps) · weight for `rows` rows of `dim` values.
void rms_norm_rows(const float* x, std::int64_t rows, std::int64_t dim, const float* weight,
                   float eps, float* out);

// kernels().isa: which table the loops run on this CPU (for logs and the benchmark).
const char* isa();

}  // namespace vla::nn::fast
