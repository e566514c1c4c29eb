# vla_nn: libtorch building blocks (LoRA/MoE-LoRA Linear, attention with RoPE + KV cache + block
# masks, Llama-style decoder, ViT, small ResNet, FiLM, projector). Every source includes torch.
file(GLOB nn_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vla_nn STATIC ${nn_sources})
target_link_libraries(vla_nn PUBLIC vla_core_torch PRIVATE vla_warnings)
vla_use_torch_pch(vla_nn)
# blas.cpp calls sgemm_ directly (the inference kernels); link the BLAS libtorch itself loads.
find_library(VLA_BLAS_LIBRARY NAMES openblas blas REQUIRED)
target_link_libraries(vla_nn PRIVATE ${VLA_BLAS_LIBRARY})
