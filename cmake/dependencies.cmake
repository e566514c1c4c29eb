# Every outside library comes from a Debian package installed by scripts/setup.
find_package(Torch REQUIRED)            # libtorch-dev (CPU): tensors and autograd
find_package(nlohmann_json 3 REQUIRED)  # JSON: configs, safetensors headers, APIs
find_package(yaml-cpp REQUIRED)         # YAML configs
find_package(CLI11 REQUIRED)            # the vla command line
find_package(spdlog REQUIRED)           # structured, levelled logging
find_package(PNG REQUIRED)              # PNG read/write
find_package(Threads REQUIRED)
find_package(mujoco REQUIRED)           # physics; its config needs libqhull-dev
find_library(OSMESA_LIBRARY OSMesa REQUIRED)  # offscreen GL without a display
find_library(TURBOJPEG_LIBRARY turbojpeg REQUIRED)
find_path(TURBOJPEG_INCLUDE_DIR turbojpeg.h REQUIRED)

# Torch's exported flags carry -D_GLIBCXX_USE_CXX11_ABI=1 and include paths; wrap them once.
add_library(vla_torch INTERFACE)
target_link_libraries(vla_torch INTERFACE ${TORCH_LIBRARIES})
