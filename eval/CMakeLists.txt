# Benchmarks (not tests: they time things). Run by hand or from the eval scripts.
if(TARGET sam_edges_train)
  add_executable(bench_edges bench_edges.cpp)
  target_link_libraries(bench_edges PRIVATE sam_edges_train sam_eval CLI11::CLI11 jemalloc)
endif()
