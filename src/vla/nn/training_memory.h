// Allocator settings for training loops (torch-free). A training step allocates and frees the
// same few hundred megabytes of temporaries every step; glibc's defaults give blocks above a
// sliding threshold their own mmap and return a freed heap top to the OS, so each step pays
// again for page faults and zeroed pages (measured: the nav flow step 89 → 56 ms, tabletop 175 →
// 118 ms at batch 16). retain_training_memory() keeps that memory in the process instead.
//
// Contract: process-wide and idempotent; memory freed by a step stays mapped for the next one
// (the process keeps its peak heap). No effect outside glibc.
#pragma once

namespace vla::nn {

void retain_training_memory();

}  // namespace vla::nn
