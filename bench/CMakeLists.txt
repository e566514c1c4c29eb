# Google Benchmark targets: built by `make test` (so they keep compiling) but never run by it.
# Run them with `make bench` or directly from build/bench/.
find_package(benchmark REQUIRED)
add_custom_target(benchmarks)

if(TARGET vla_sim)
  add_executable(sim_bench sim_bench.cpp)
  target_link_libraries(sim_bench PRIVATE vla_sim benchmark::benchmark vla_warnings)
  add_dependencies(benchmarks sim_bench)
endif()
