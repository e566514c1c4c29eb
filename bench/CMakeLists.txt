# Google Benchmark targets: built by `make test` (so they keep compiling) but never run by it.
# Run them with `make bench` or directly from build/bench/.
find_package(benchmark REQUIRED)
add_custom_target(benchmarks)
