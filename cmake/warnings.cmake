# vla_warnings: the warning set every project target compiles with.
add_library(vla_warnings INTERFACE)
target_compile_options(vla_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)
