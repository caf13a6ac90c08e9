# Benchmarks (not tests: they time things). Run by hand or from the eval scripts.
if(TARGET sam_nn)
  add_executable(bench_edges bench_edges.cpp)
  target_link_libraries(bench_edges PRIVATE sam_edges CLI11::CLI11 jemalloc)
endif()
